// Run store: round trip, filters, liveness of killed runs, and a SIGKILL in the middle of writes.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "store/atomic_file.hpp"
#include "store/run_store.hpp"

using namespace dem::store;
namespace fs = std::filesystem;

namespace {
fs::path tempDb(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("seedlab-store-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto p = dir / name;
  fs::remove(p);
  fs::remove(p.string() + "-wal");
  fs::remove(p.string() + "-shm");
  return p;
}
}  // namespace

TEST_CASE("run store records a run from start to finish", "[store]") {
  auto path = tempDb("roundtrip.sqlite");
  auto store = RunStore::open(path.string());
  REQUIRE(store);
  NewRun nr{.rig = "sphere_drop", .params = {{"drop.height_m", 0.2}}, .seed = 42, .codeVersion = "test",
            .outDir = "/tmp/x", .campaign = "c1", .pointKey = "p3"};
  auto id = store->begin(nr);
  REQUIRE(id);
  auto rec = store->get(*id);
  REQUIRE(rec);
  CHECK(rec->status == RunStatus::Running);
  CHECK(rec->processAlive);  // this process
  CHECK(rec->effectiveStatus() == RunStatus::Running);
  CHECK(rec->params["drop.height_m"].get<double>() == 0.2);
  CHECK(rec->seed == 42);
  REQUIRE(store->finish(*id, RunStatus::Done, {{"e", 0.5}}, {"/tmp/x/result.json"}));
  rec = store->get(*id);
  REQUIRE(rec);
  CHECK(rec->status == RunStatus::Done);
  CHECK(rec->measured["e"].get<double>() == 0.5);
  CHECK(rec->files == std::vector<std::string>{"/tmp/x/result.json"});
  CHECK(!rec->endedAt.empty());
  CHECK(rec->endedAt >= rec->startedAt);

  auto byCampaign = store->list({.rig = {}, .status = std::nullopt, .campaign = "c1", .pointKey = "p3", .limit = 0});
  REQUIRE(byCampaign);
  CHECK(byCampaign->size() == 1);
  auto other = store->list({.rig = "drop_tower", .status = std::nullopt, .campaign = {}, .pointKey = {}, .limit = 0});
  REQUIRE(other);
  CHECK(other->empty());
  CHECK(!store->finish(9999, RunStatus::Done, nullptr, {}));
}

TEST_CASE("a run whose process died reads as interrupted, never done", "[store]") {
  auto path = tempDb("dead.sqlite");
  pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    auto store = RunStore::open(path.string());
    if (!store) ::_exit(3);
    if (!store->begin({.rig = "r", .params = {}, .seed = 1, .codeVersion = "t", .outDir = "", .campaign = {}, .pointKey = {}}))
      ::_exit(4);
    ::pause();  // "running" until killed
    ::_exit(0);
  }
  // Wait until the child's record exists, then kill it hard. The wait ends as soon as the record
  // is there, or the child has exited (its code says why: 3, no store; 4, no record). Its limit
  // is generous: a full-suite run on the loaded 2-core machine once failed this test with a
  // 5-second limit, and creating the database syncs the disk.
  bool recorded = false;
  int early = -1;  // the child's exit status, if it exited before being killed
  for (int i = 0; i < 6000 && !recorded && early < 0; ++i) {
    auto s = RunStore::open(path.string());
    if (s) {
      auto l = s->list();
      recorded = l && !l->empty();
    }
    int st = 0;
    if (!recorded && ::waitpid(child, &st, WNOHANG) == child) early = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (!recorded && early < 0) ::usleep(10000);
  }
  if (early < 0) {
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
  }
  INFO("the child exited early with status " << early);
  REQUIRE(recorded);
  auto store = RunStore::open(path.string());
  REQUIRE(store);
  auto runs = store->list();
  REQUIRE(runs);
  REQUIRE(runs->size() == 1);
  CHECK(runs->front().status == RunStatus::Running);
  CHECK_FALSE(runs->front().processAlive);
  CHECK(runs->front().effectiveStatus() == RunStatus::Interrupted);
  auto reaped = store->reapDead();
  REQUIRE(reaped);
  CHECK(*reaped == 1);
  CHECK(store->get(runs->front().id)->status == RunStatus::Interrupted);
}

TEST_CASE("SIGKILL in the middle of writes leaves every finished run intact", "[store]") {
  auto path = tempDb("kill.sqlite");
  for (int round = 0; round < 3; ++round) {
    pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      auto store = RunStore::open(path.string());
      if (!store) ::_exit(3);
      for (int i = 0;; ++i) {
        auto id = store->begin({.rig = "r", .params = {{"i", i}}, .seed = static_cast<std::uint64_t>(i),
                                .codeVersion = "t", .outDir = "", .campaign = {}, .pointKey = {}});
        if (!id) ::_exit(4);
        // measured carries a checksum of the record so that a torn write would be visible.
        if (!store->finish(*id, RunStatus::Done, {{"id", *id}, {"twice_seed", 2 * i}}, {"f" + std::to_string(*id)}))
          ::_exit(5);
      }
    }
    ::usleep(static_cast<useconds_t>(60000 + 37000 * round));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    REQUIRE(WIFSIGNALED(status));
  }
  auto store = RunStore::open(path.string());
  REQUIRE(store);
  CHECK(store->integrityCheck() == "ok");
  auto runs = store->list();
  REQUIRE(runs);
  REQUIRE(runs->size() > 3);
  int done = 0, notDone = 0;
  for (const auto& r : *runs) {
    if (r.status == RunStatus::Done) {
      ++done;
      CHECK(r.measured["id"].get<std::int64_t>() == r.id);
      CHECK(r.measured["twice_seed"].get<std::int64_t>() == 2 * static_cast<std::int64_t>(r.seed));
      CHECK(r.files == std::vector<std::string>{"f" + std::to_string(r.id)});
    } else {
      ++notDone;
      CHECK(r.effectiveStatus() == RunStatus::Interrupted);
      CHECK(r.measured.is_null());
    }
  }
  CHECK(done > 0);
  CHECK(notDone <= 3);  // at most the one in flight per killed process
}

TEST_CASE("atomic file write replaces the whole file", "[store]") {
  auto dir = fs::temp_directory_path() / ("seedlab-atomic-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto f = dir / "a.json";
  REQUIRE(writeFileAtomic(f, "first"));
  REQUIRE(writeFileAtomic(f, "second, longer"));
  std::ifstream in(f);
  std::string s((std::istreambuf_iterator<char>(in)), {});
  CHECK(s == "second, longer");
  int leftovers = 0;
  for (auto& e : fs::directory_iterator(dir)) leftovers += e.path().filename() != "a.json";
  CHECK(leftovers == 0);
  CHECK_FALSE(writeFileAtomic(dir / "no-such-folder" / "x", "y"));

  // Threads writing one file: every write succeeds, the file is always one whole text, and no
  // temporary is left (a temporary named by the process alone was shared between threads).
  std::vector<std::string> texts;
  for (int t = 0; t < 4; ++t) texts.push_back(std::string(100000 + t, static_cast<char>('a' + t)));
  std::atomic<int> failures{0};
  {
    std::vector<std::jthread> pool;
    for (int t = 0; t < 4; ++t)
      pool.emplace_back([&, t] {
        for (int k = 0; k < 50; ++k)
          if (!writeFileAtomic(f, texts[static_cast<std::size_t>(t)])) ++failures;
      });
  }
  CHECK(failures == 0);
  std::ifstream in2(f);
  const std::string last((std::istreambuf_iterator<char>(in2)), {});
  CHECK(std::find(texts.begin(), texts.end(), last) != texts.end());
  leftovers = 0;
  for (auto& e : fs::directory_iterator(dir)) leftovers += e.path().filename() != "a.json";
  CHECK(leftovers == 0);
}

TEST_CASE("threads that open a new store at the same moment all get it", "[store]") {
  // A sweep's or a campaign's workers each open their own handle; on a new database they race
  // to switch it to WAL and create the tables (SQLite answers one of them SQLITE_BUSY at once).
  for (int round = 0; round < 10; ++round) {
    auto path = tempDb(fmt::format("race_{}.sqlite", round));
    constexpr int cThreads = 4;
    std::vector<std::string> errors(cThreads);
    std::vector<std::int64_t> ids(cThreads, 0);
    {
      std::vector<std::jthread> pool;
      for (int t = 0; t < cThreads; ++t)
        pool.emplace_back([&, t] {
          auto st = dem::store::RunStore::open(path.string());
          if (!st) {
            errors[static_cast<std::size_t>(t)] = st.error();
            return;
          }
          auto id = st->begin({.rig = "sphere_drop", .params = nlohmann::json::object(), .seed = 1, .codeVersion = "test", .outDir = "", .campaign = "", .pointKey = ""});
          if (id) ids[static_cast<std::size_t>(t)] = *id;
          else errors[static_cast<std::size_t>(t)] = id.error();
        });
    }
    for (int t = 0; t < cThreads; ++t) {
      INFO("round " << round << ", thread " << t << ": " << errors[static_cast<std::size_t>(t)]);
      CHECK(errors[static_cast<std::size_t>(t)].empty());
      CHECK(ids[static_cast<std::size_t>(t)] > 0);
    }
    auto st = dem::store::RunStore::open(path.string());
    REQUIRE(st);
    CHECK(st->list()->size() == static_cast<std::size_t>(cThreads));
  }
}

TEST_CASE("relocate moves the records of a renamed run folder, and only those", "[store]") {
  auto path = tempDb("relocate.sqlite");
  auto st = dem::store::RunStore::open(path.string());
  REQUIRE(st);
  auto add = [&](const std::string& dir, std::vector<std::string> files) {
    auto id = st->begin({.rig = "sphere_drop", .params = nlohmann::json::object(), .seed = 1, .codeVersion = "t", .outDir = dir,
                         .campaign = "", .pointKey = ""});
    REQUIRE(id);
    REQUIRE(st->finish(*id, dem::store::RunStatus::Done, nlohmann::json::object(), files));
    return *id;
  };
  const auto a = add("/x/out", {"/x/out/result.json", "/elsewhere/log.txt"});
  const auto b = add("/x/outer", {"/x/outer/result.json"});  // a name that starts like the moved one
  auto moved = st->relocate("/x/out", "/x/out.run-1");
  REQUIRE(moved);
  CHECK(*moved == 1);
  auto ra = st->get(a), rb = st->get(b);
  REQUIRE(ra);
  REQUIRE(rb);
  CHECK(ra->outDir == "/x/out.run-1");
  CHECK(ra->files == std::vector<std::string>{"/x/out.run-1/result.json", "/elsewhere/log.txt"});
  CHECK(rb->outDir == "/x/outer");
  CHECK(rb->files == std::vector<std::string>{"/x/outer/result.json"});
}
