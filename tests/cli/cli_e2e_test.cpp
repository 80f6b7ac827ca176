// End-to-end checks of the seedlab binary: listing, version, bad input, output layout, and the
// fate of interrupted runs. Each runs the real executable in a subprocess.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "media/video_writer.hpp"
#include "store/run_store.hpp"

namespace fs = std::filesystem;

namespace {

struct Output {
  int code = -1;
  std::string text;
};

fs::path scratch(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("seedlab-e2e-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir.parent_path());
  return dir;
}

Output runSeedlab(const std::string& args) {
  std::string cmd = std::string(SEEDLAB_BINARY) + " " + args + " 2>&1";
  Output out;
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out.text += buf;
  int status = ::pclose(p);
  out.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return out;
}

pid_t spawnSeedlab(const std::vector<std::string>& args) {
  pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(SEEDLAB_BINARY));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execv(SEEDLAB_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Waits until the store holds a 'running' record (the run has started its loop).
bool waitForRunning(const fs::path& db) {
  for (int i = 0; i < 300; ++i) {
    if (fs::exists(db)) {
      auto s = dem::store::RunStore::open(db.string());
      if (s) {
        auto l = s->list({.rig = {}, .status = dem::store::RunStatus::Running, .campaign = {}, .pointKey = {}, .limit = 0});
        if (l && !l->empty()) return true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace

TEST_CASE("seedlab rigs lists every rig, one per line, name first", "[cli]") {
  auto out = runSeedlab("rigs");
  CHECK(out.code == 0);
  for (auto name : {"drop_tower ", "tilting_box ", "ramp_45 ", "direct_shear ", "piling_box ", "sphere_drop "})
    CHECK((out.text.find(std::string("\n") + name) != std::string::npos || out.text.rfind(name, 0) == 0));
}

TEST_CASE("seedlab --version names the git commit", "[cli]") {
  auto out = runSeedlab("--version");
  CHECK(out.code == 0);
  CHECK_THAT(out.text, Catch::Contains("commit"));
}

TEST_CASE("bad input exits non-zero with one clear line and leaves nothing behind", "[cli]") {
  auto dir = scratch("bad");
  auto db = dir.string() + ".sqlite";
  auto cfg = scratch("typo.toml");
  std::ofstream(cfg) << "[drop]\nhieght_m = 0.3\n";
  auto mat = scratch("broken_materials.json");
  std::ofstream(mat) << "{\"materials\": {\"soil\": {\"density\": -5}}}\n";
  struct Case {
    std::string args, expect;
  };
  std::vector<Case> cases = {
      {"run nosuchrig", "unknown rig 'nosuchrig'"},
      {"run sphere_drop --config " + cfg.string(), "unknown key 'drop.hieght_m'"},
      {"run sphere_drop --set engine.time_step_s=-1e-6", "engine.time_step_s"},
      {"run sphere_drop --set data.materials=/no/such/materials.json", "/no/such/materials.json"},
      // Found by the rig's check, before the run's folder or record exists.
      {"run drop_tower --bed live", "run.bed = live is not supported"},
      {"run ramp_45 --bed live", "run.bed = live is not supported"},
      {"run drop_tower --set data.materials=" + mat.string(), mat.string()},
      {"run tilting_box --set tilt.start_deg=70 --set tilt.max_deg=60", "tilt.start_deg"},
  };
  for (const auto& c : cases) {
    auto out = runSeedlab(c.args + " --out " + dir.string() + " --store " + db);
    INFO(c.args << " -> " << out.text);
    CHECK(out.code != 0);
    CHECK_THAT(out.text, Catch::Contains(c.expect));
    CHECK(std::count(out.text.begin(), out.text.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir));
  }
  // Nor a record of a run.
  if (fs::exists(db)) {
    auto store = dem::store::RunStore::open(db);
    REQUIRE(store);
    CHECK(store->list()->empty());
  }
}

TEST_CASE("a run writes config, result, PNG and MP4 and records itself", "[cli][slow]") {
  auto dir = scratch("ok");
  auto db = dir.string() + ".sqlite";
  auto out = runSeedlab("run sphere_drop --out " + dir.string() + " --store " + db + " --set video.width=320 --set video.height=240");
  INFO(out.text);
  REQUIRE(out.code == 0);
  for (auto f : {"config.toml", "config.json", "result.json", "sphere_drop.png", "sphere_drop.mp4", "trajectory.csv"})
    CHECK(fs::exists(dir / f));
  auto result = readJson(dir / "result.json");
  for (auto k : {"rig", "quantity", "unit", "instrument", "truth", "preset", "engine", "params"}) CHECK(result.contains(k));
  CHECK(result["rig"] == "sphere_drop");
  CHECK(result["instrument"]["values"].size() == 1);
  CHECK(result["params"]["run.random_seed"].is_number_integer());
  // The restitution the engine gives back is the input one (physics.md 1.2), within 2 %.
  CHECK(result["truth"]["mean"].get<double>() == Approx(0.5).epsilon(0.02));
  auto cfg = readJson(dir / "config.json");
  CHECK(cfg == result["params"]);
  auto video = dem::media::probeVideo(dir / "sphere_drop.mp4");
  REQUIRE(video);
  CHECK(video->codec == "h264");
  CHECK(video->width == 320);
  CHECK(video->frames == result["extra"]["video_frames"].get<long long>());
  int staging = 0;
  for (auto& e : fs::directory_iterator(dir)) staging += e.path().filename().string().rfind(".staging", 0) == 0;
  CHECK(staging == 0);
  auto store = dem::store::RunStore::open(db);
  REQUIRE(store);
  auto runs = store->list();
  REQUIRE(runs);
  REQUIRE(runs->size() == 1);
  CHECK(runs->front().status == dem::store::RunStatus::Done);
  CHECK(runs->front().measured["quantity"] == "restitution");

  // The folder now holds a finished run: another run into it moves that run, whole, to DIR.run-1
  // (its run id) and its store record with it, then writes its own.
  const std::string before = readText(dir / "result.json");
  auto again = runSeedlab("run sphere_drop --no-video --set drop.restitution=0.3 --out " + dir.string() + " --store " + db);
  INFO(again.text);
  REQUIRE(again.code == 0);
  const fs::path archive = dir.string() + ".run-1";
  CHECK_THAT(again.text, Catch::Contains(archive.string()));
  CHECK(readText(archive / "result.json") == before);
  CHECK(readJson(dir / "result.json")["params"]["drop.restitution"] == 0.3);
  auto first = store->get(1);
  REQUIRE(first);
  CHECK(first->outDir == fs::absolute(archive).string());
  for (const auto& f : first->files) CHECK(fs::exists(f));
  CHECK(store->list()->size() == 2);
}

TEST_CASE("SIGINT and SIGKILL never leave a run marked done; the next run works", "[cli][slow]") {
  auto dir = scratch("killed");
  auto db = dir.string() + ".sqlite";
  std::vector<std::string> longRun = {"run", "sphere_drop", "--out", dir.string(), "--store", db, "--no-video",
                                      "--set", "drop.height_m=5", "--set", "engine.time_step_s=1e-7"};
  for (int sig : {SIGINT, SIGKILL}) {
    pid_t pid = spawnSeedlab(longRun);
    REQUIRE(waitForRunning(db));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (sig == SIGINT) {
      REQUIRE(WIFEXITED(status));
      CHECK(WEXITSTATUS(status) == 130);
    }
    CHECK_FALSE(fs::exists(dir / "result.json"));
    auto store = dem::store::RunStore::open(db);
    REQUIRE(store);
    auto runs = store->list();
    REQUIRE(runs);
    REQUIRE(!runs->empty());
    CHECK(runs->front().effectiveStatus() == dem::store::RunStatus::Interrupted);
  }
  auto listing = runSeedlab("runs --store " + db);
  CHECK_THAT(listing.text, Catch::Contains("interrupted"));
  CHECK_THAT(listing.text, Catch::Contains("gone"));  // the SIGKILLed one: 'running' with a dead process
  auto ok = runSeedlab("run sphere_drop --no-video --out " + dir.string() + " --store " + db);
  CHECK(ok.code == 0);
  CHECK(fs::exists(dir / "result.json"));
}

TEST_CASE("a campaign killed with SIGKILL and started again runs each design point exactly once", "[cli][slow]") {
  auto dir = scratch("campaign");
  auto db = dir.string() + ".sqlite";
  auto plan = scratch("plan.toml");
  std::ofstream(plan) << R"(name = "kill-test"
rig = "sphere_drop"
design = "full_factorial"
centre_points = 2
jobs = 1
model = "2fi"
response = "truth"
[[factor]]
key = "drop.restitution"
low = 0.3
high = 0.7
[[factor]]
key = "drop.height_m"
low = 0.05
high = 0.1
[set]
"engine.time_step_s" = 5e-6
)";
  std::vector<std::string> args = {"calibrate", plan.string(), "--out", dir.string(), "--store", db};
  pid_t pid = spawnSeedlab(args);
  bool killed = false;
  for (int i = 0; i < 3000 && !killed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!fs::exists(db)) continue;
    auto s = dem::store::RunStore::open(db);
    if (!s) continue;
    auto done = s->list({.rig = {}, .status = dem::store::RunStatus::Done, .campaign = "kill-test", .pointKey = {}, .limit = 0});
    if (done && done->size() >= 2) {
      ::kill(pid, SIGKILL);
      killed = true;
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(killed);
  auto again = runSeedlab("calibrate " + plan.string() + " --out " + dir.string() + " --store " + db);
  INFO(again.text);
  REQUIRE(again.code == 0);
  CHECK(fs::exists(dir / "report.md"));
  auto s = dem::store::RunStore::open(db);
  REQUIRE(s);
  auto all = s->list({.rig = {}, .status = std::nullopt, .campaign = "kill-test", .pointKey = {}, .limit = 0});
  REQUIRE(all);
  std::map<std::string, int> doneCount;
  for (const auto& run : *all)
    if (run.status == dem::store::RunStatus::Done) ++doneCount[run.pointKey];
  CHECK(doneCount.size() == 6);
  for (const auto& [key, n] : doneCount) {
    INFO(key);
    CHECK(n == 1);
  }
}

TEST_CASE("seedlab verify runs a case, prints the table and the summary, and writes JSON", "[cli]") {
  const fs::path dir = scratch("verify");
  fs::create_directories(dir);
  const fs::path json = dir / "verify.json";
  auto out = runSeedlab("verify --filter chung_ooi_1 --json " + json.string());
  INFO(out.text);
  CHECK(out.code == 0);
  CHECK(out.text.find("case") != std::string::npos);
  CHECK(out.text.find("quantity") != std::string::npos);
  CHECK(out.text.find("expected") != std::string::npos);
  CHECK(out.text.find("Chung & Ooi 2011 test 1") != std::string::npos);
  CHECK(out.text.find("verify: 1 of 1 cases passed") != std::string::npos);
  REQUIRE(fs::exists(json));
  const auto j = readJson(json);
  CHECK(j["passed"] == true);
  CHECK(j["results"].size() == 8);
  // No matching case is a usage error naming the filter.
  auto none = runSeedlab("verify --filter no_such_case");
  CHECK(none.code == 2);
  CHECK(none.text.find("no_such_case") != std::string::npos);
}

namespace {

/// `gap diagnose` on the paper's lab data (converted into dir) with its naive baseline, output dir/d.
std::string paperDiagnoseCommand(const fs::path& dir) {
  fs::create_directories(dir);
  const auto lab = (dir / "lab.json").string(), model = (dir / "naive.toml").string();
  REQUIRE(runSeedlab("gap convert --out " + lab).code == 0);
  REQUIRE(runSeedlab("gap baseline --lab " + lab + " --kind naive --out " + model).code == 0);
  return "gap diagnose --lab " + lab + " --model " + model + " --out " + (dir / "d").string();
}

/// `seedlab ARGS` is a usage error (exit 2) whose message contains every one of `needles`.
void checkUsageError(const std::string& args, std::initializer_list<std::string> needles) {
  auto out = runSeedlab(args);
  INFO("seedlab " << args << "\n" << out.text);
  CHECK(out.code == 2);
  for (const auto& n : needles) CHECK_THAT(out.text, Catch::Contains(n));
}

}  // namespace

TEST_CASE("gap diagnose --leave-out names a held-out rig the lab file lacks, and writes nothing", "[cli]") {
  const auto dir = scratch("loro");
  // The paper's lab data hold no piling angle (withheld): nothing to predict.
  auto out = runSeedlab(paperDiagnoseCommand(dir) + " --with-piling --leave-out piling_box");
  INFO(out.text);
  CHECK(out.code != 0);
  CHECK_THAT(out.text, Catch::Contains("--leave-out piling_box") && Catch::Contains("no 'piling_box' observation"));
  CHECK_FALSE(fs::exists(dir / "d"));
}

TEST_CASE("gap diagnose --predict refuses a rig the lab data measure and an unknown rig, naming them", "[cli]") {
  const auto dir = scratch("predict");
  const std::string base = paperDiagnoseCommand(dir);
  checkUsageError(base + " --predict drop_tower", {"--predict drop_tower", "diagnosed, not predicted"});
  checkUsageError(base + " --predict warp_tower", {"warp_tower", "piling_box"});
  CHECK_FALSE(fs::exists(dir / "d"));
}

TEST_CASE("gap blindtest refuses a malformed --condition, a rig outside --rigs and a baseline with effects", "[cli]") {
  const auto dir = scratch("blind_args");
  const std::string base = "gap blindtest --draws 1 --rigs drop_tower --out " + (dir / "b").string();
  checkUsageError(base + " --condition camera.reference=centroid", {"--condition 'camera.reference=centroid'", "RIG:key=value"});
  checkUsageError(base + " --condition ramp_45:ramp.max_time_s=5", {"rig 'ramp_45' is not in --rigs"});
  fs::create_directories(dir);
  const auto model = dir / "with_effect.toml";
  std::ofstream(model) << "[effects]\nair_drag = [0.9]\n";
  checkUsageError(base + " --model " + model.string(), {model.string(), "no effects"});
  CHECK_FALSE(fs::exists(dir / "b"));
}

TEST_CASE("bench memory prints one positive bandwidth per working set and refuses options out of range", "[cli]") {
  auto out = runSeedlab("bench memory --sizes 0.25 1 --repeats 1");
  INFO(out.text);
  REQUIRE(out.code == 0);
  std::istringstream in(out.text);
  std::string line;
  std::vector<double> sizes, rates;
  while (std::getline(in, line)) {
    double mib = 0.0, rate = 0.0;
    if (std::sscanf(line.c_str(), " %lf MiB: %lf GB/s", &mib, &rate) == 2) sizes.push_back(mib), rates.push_back(rate);
  }
  CHECK(sizes == std::vector<double>{0.25, 1.0});
  for (double r : rates) CHECK((std::isfinite(r) && r > 0.0));
  CHECK_THAT(out.text, Catch::Contains("largest working set within 20 % of the best bandwidth"));

  for (auto [args, option] : {std::pair{"--repeats 0", "--repeats"}, std::pair{"--sizes 0", "--sizes"}, std::pair{"--threads 0", "--threads"}}) {
    auto bad = runSeedlab(std::string("bench memory ") + args);
    INFO(args << " -> " << bad.text);
    CHECK(bad.code != 0);
    CHECK_THAT(bad.text, Catch::Contains(option));
  }
}

namespace {

/// A loose lattice laid out as gen_lattice.py lays it (R = 1.35 mm, spacing 2.9 mm, layer pitch
/// 1.9 mm, odd layers shifted by half a spacing), without the jitter: nx * ny * layers spheres.
fs::path writeLattice(const fs::path& dir, int nx, int ny, int layers) {
  const double a = 2.9e-3, hz = 1.9e-3, r = 1.35e-3;
  fs::create_directories(dir);
  const auto path = dir / ("lattice_" + std::to_string(nx * ny * layers) + ".xyz");
  std::ofstream f(path);
  f << nx * ny * layers << " " << (nx + 0.5) * a << " " << (ny + 0.5) * a << " " << 0.04 << "\n";
  for (int k = 0; k < layers; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double sh = 0.5 * a * (k % 2);
        f << (i + 0.5) * a + sh << " " << (j + 0.5) * a + sh << " " << r + 0.05e-3 + k * hz << "\n";
      }
  return path;
}

}  // namespace

TEST_CASE("bench scaling times every bed in every round, compares sizes and thread counts, and refuses bad options", "[cli]") {
  const auto dir = scratch("scaling");
  const auto small = writeLattice(dir, 3, 2, 2), large = writeLattice(dir, 6, 4, 2);
  const std::string base = "bench scaling --lattice " + small.string() + " " + large.string();
  const auto plot = dir / "rounds.png";
  auto out = runSeedlab(base + " --threads 1 2 --rounds 2 --block-particle-steps 1e4 --settle-steps 20 --plot " + plot.string());
  INFO(out.text);
  REQUIRE(out.code == 0);
  // The plot of the rounds is a PNG.
  std::ifstream png(plot, std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  CHECK(std::string(magic + 1, 3) == "PNG");
  // Every bed holds the lattice's spheres, each lattice with each thread count.
  for (const char* bed : {"lattice_12.xyz, 12 bodies, 1 thread(s)", "lattice_12.xyz, 12 bodies, 2 thread(s)", "lattice_48.xyz, 48 bodies, 1 thread(s)",
                          "lattice_48.xyz, 48 bodies, 2 thread(s)"})
    CHECK_THAT(out.text, Catch::Contains(std::string("settled ") + bed));
  // One line per round, with one positive, finite cost per bed.
  std::istringstream in(out.text);
  std::string line;
  int rounds = 0;
  while (std::getline(in, line)) {
    const auto colon = line.find("beds 1-4:");
    if (line.rfind("round ", 0) != 0 || colon == std::string::npos) continue;
    ++rounds;
    std::istringstream values(line.substr(colon + 9));
    std::vector<double> ns;
    for (double v; values >> v;) ns.push_back(v);
    CHECK(ns.size() == 4);
    for (double v : ns) CHECK((std::isfinite(v) && v > 0.0));
  }
  CHECK(rounds == 2);
  // Each bed's summary splits its blocks' time by phase, the contact pass taking some of it.
  std::istringstream summary(out.text);
  int split = 0;
  while (std::getline(summary, line)) {
    const auto at = line.find("contact forces ");
    if (line.rfind("  bed ", 0) != 0 || at == std::string::npos) continue;
    ++split;
    CHECK(std::stod(line.substr(at + 15)) > 0.0);
  }
  CHECK(split == 4);
  // Sizes compared at each thread count, thread counts at each size.
  for (const char* s : {"size: 12 -> 48 bodies on 1 thread(s)", "size: 12 -> 48 bodies on 2 thread(s)", "threads: 12 bodies, 2 thread(s) over 1",
                        "threads: 48 bodies, 2 thread(s) over 1"})
    CHECK_THAT(out.text, Catch::Contains(s));

  checkUsageError(base + " --rounds 0", {"--rounds 0", "1-50"});
  checkUsageError(base + " --threads 1 0", {"--threads 0", "1-256"});
  checkUsageError(base + " --block-particle-steps 10", {"--block-particle-steps 10", "1e4-1e10"});
  checkUsageError(base + " --settle-steps -1", {"--settle-steps -1", "0-1000000"});
  // A plot that cannot be written: named, after the rounds.
  auto unwritable = runSeedlab(base + " --rounds 1 --block-particle-steps 1e4 --settle-steps 0 --plot " + (dir / "no" / "such" / "dir.png").string());
  INFO(unwritable.text);
  CHECK(unwritable.code == 1);
  CHECK_THAT(unwritable.text, Catch::Contains("--plot"));
  // A lattice shorter than its header says: named, with how far it got.
  const auto cut = dir / "cut.xyz";
  std::ofstream(cut) << "12 0.01 0.01 0.04\n0.001 0.001 0.002\n";
  auto bad = runSeedlab("bench scaling --lattice " + cut.string());
  INFO(bad.text);
  CHECK(bad.code == 1);
  CHECK_THAT(bad.text, Catch::Contains(cut.string()));
  CHECK_THAT(bad.text, Catch::Contains("ends after 1 of 12 points"));
}

TEST_CASE("gap blindtest stopped by SIGINT keeps its finished rig runs; the same command resumes with the same result",
          "[cli][slow]") {
  const auto dir = scratch("blind_resume");
  const std::vector<std::string> args = {"gap",     "blindtest", "--draws", "1",   "--rigs", "drop_tower", "--seeds", "sphere",
                                         "--effects", "air_drag", "--budget", "2", "--jobs", "2",          "--out",   dir.string()};
  std::string line;
  for (const auto& a : args) line += a + " ";
  const fs::path cache = dir / "rig_runs.json";
  pid_t pid = spawnSeedlab(args);
  // Stopped once the first rig runs are in the cache file.
  bool saved = false;
  for (int i = 0; i < 600 && !saved; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    saved = fs::exists(cache);
  }
  REQUIRE(saved);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  CHECK_FALSE(fs::exists(dir / "blindtest.json"));
  const auto kept = readJson(cache)["runs"].size();
  CHECK(kept > 0);
  auto resumed = runSeedlab(line);
  INFO(resumed.text);
  REQUIRE(resumed.code == 0);
  // The finished runs are served from the file, not run again.
  long runs = -1, cached = -1;
  const auto at = resumed.text.find("wall time:");
  REQUIRE(at != std::string::npos);
  REQUIRE(std::sscanf(resumed.text.c_str() + at, "wall time: %*f s (%ld rig runs, %ld cached)", &runs, &cached) == 2);
  CHECK(cached >= static_cast<long>(kept));
  // The same result as an uninterrupted run: the runs are deterministic, cached or not.
  const auto full = scratch("blind_full");
  std::string fullLine = line.substr(0, line.rfind("--out")) + "--out " + full.string();
  auto plain = runSeedlab(fullLine);
  REQUIRE(plain.code == 0);
  const auto a = readJson(dir / "blindtest.json")["draws"], b = readJson(full / "blindtest.json")["draws"];
  REQUIRE(a.size() == 1);
  REQUIRE(b.size() == 1);
  for (const char* k : {"hidden", "hidden_params", "diagnosed", "fitted_strength", "strength_error"}) {
    INFO(k);
    CHECK(a[0][k] == b[0][k]);
  }
}
