// The real simulator: quantities -> rig runs (one per replicate) -> instrument values.
//
// Each call resolves, per quantity, the rig's settings from the composed model configuration
// (see the header for the key conventions), then runs the replicates that are not cached on a
// small pool of threads. Every rig run is single-threaded (run.threads = 1) and writes its files
// into a scratch folder of its own, removed afterwards; nothing of a rig's output is altered.
#include "gap/rig_simulator.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "rigs/params.hpp"
#include "rigs/rig.hpp"
#include "rigs/rig_common.hpp"
#include "store/atomic_file.hpp"

namespace dem::gap {

namespace fs = std::filesystem;

namespace {

constexpr double cSlowRunLog = 20.0;  ///< rig runs longer than this get a log line of their own (unit: s)

const rigs::ParamSchema& schemaOf(const std::string& rig) {
  static std::mutex m;
  static std::map<std::string, rigs::ParamSchema> cache;
  std::lock_guard lock(m);
  auto it = cache.find(rig);
  if (it != cache.end()) return it->second;
  const rigs::RigInfo* info = rigs::findRig(rig);
  if (!info) throw std::runtime_error(fmt::format("rig simulator: no rig '{}' (see seedlab rigs)", rig));
  return cache.emplace(rig, info->make()->schema()).first->second;
}

bool anyRigHas(const std::string& key) {
  for (const auto& r : rigs::rigRegistry())
    if (schemaOf(r.name).find(key)) return true;
  return false;
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
}

// "12mm" -> metres.
std::expected<double, std::string> lengthMetres(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::unexpected(fmt::format("'{}' is not a number with a length unit", text));
  }
  const std::string unit = text.substr(used);
  if (unit == "m") return v;
  if (unit == "mm") return v * 1e-3;
  if (unit == "cm") return v * 1e-2;
  return std::unexpected(fmt::format("'{}': use a length unit m, cm or mm", text));
}

nlohmann::json parseValue(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception&) {
    return text;  // a bare word (a choice)
  }
}

}  // namespace

std::expected<nlohmann::json, std::string> rigOverrides(const nlohmann::json& cfg, const Quantity& q,
                                                        const std::string& preset) {
  if (!rigs::findRig(q.rig)) return std::unexpected(fmt::format("rig simulator: no rig '{}' (see seedlab rigs)", q.rig));
  const rigs::ParamSchema& schema = schemaOf(q.rig);
  nlohmann::json over = nlohmann::json::object();
  auto apply = [&](std::string key, const nlohmann::json& value, const std::string& origin) -> std::expected<void, std::string> {
    if (auto colon = key.find(':'); colon != std::string::npos) {
      if (key.substr(0, colon) != q.rig) return {};
      key = key.substr(colon + 1);
    }
    replaceAll(key, "{seed}", q.seed);
    if (key.rfind("materials.seed_soil.", 0) == 0) key = fmt::format("interaction.{}-soil.{}", q.seed, key.substr(20));
    if (key == "run.reps") return {};
    const rigs::ParamSpec* spec = schema.find(key);
    if (!spec) {
      if (anyRigHas(key)) return {};
      return std::unexpected(fmt::format("{}: '{}' is not a setting of any rig (see seedlab run RIG --help); nearest for {}: '{}'",
                                         origin, key, q.rig, schema.closestKey(key)));
    }
    nlohmann::json v = value;
    if (spec->type == rigs::ParamType::Int && v.is_number()) v = static_cast<long long>(std::llround(v.get<double>()));
    over[key] = v;
    return {};
  };
  if (cfg.is_object())
    for (const auto& [k, v] : cfg.items()) {
      if (k == "per_seed") continue;
      if (auto ok = apply(k, v, "model"); !ok) return std::unexpected(ok.error());
    }
  if (cfg.is_object() && cfg.contains("per_seed") && cfg["per_seed"].contains(q.seed))
    for (const auto& [k, v] : cfg["per_seed"][q.seed].items())
      if (auto ok = apply(k, v, "model per_seed." + q.seed); !ok) return std::unexpected(ok.error());
  // The condition: "key=value" items.
  std::string cond = q.condition;
  replaceAll(cond, ";", ",");
  std::size_t start = 0;
  while (start < cond.size()) {
    std::size_t end = cond.find(',', start);
    if (end == std::string::npos) end = cond.size();
    std::string item = cond.substr(start, end - start);
    start = end + 1;
    item.erase(0, item.find_first_not_of(' '));
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      return std::unexpected(fmt::format("quantity {}: condition item '{}' is not key=value", q.key(), item));
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    if (k == "drop_height") {
      auto h = lengthMetres(v);
      if (!h) return std::unexpected(fmt::format("quantity {}: condition drop_height: {}", q.key(), h.error()));
      over["drop.height_m"] = *h;
      continue;
    }
    if (!schema.find(k))
      return std::unexpected(fmt::format("quantity {}: condition '{}' is not a setting of {} (see seedlab run {} --help)",
                                         q.key(), k, q.rig, q.rig));
    if (auto ok = apply(k, parseValue(v), "condition of " + q.key()); !ok) return std::unexpected(ok.error());
  }
  if (std::find(rigs::cSeedKinds.begin(), rigs::cSeedKinds.end(), q.seed) != rigs::cSeedKinds.end() && schema.find("run.seed_kind"))
    over["run.seed_kind"] = q.seed;
  // The shear box's quantity is the maximum shear strength at shear.report_load_kPa. The other
  // normal loads of its Mohr-Coulomb series do not enter it (every load shears a fresh sample of
  // the replicate's seed), so the simulator runs that load alone unless the model lists the loads.
  if (q.rig == "direct_shear" && !over.contains("shear.normal_loads_kPa")) {
    const nlohmann::json report = over.contains("shear.report_load_kPa") ? over["shear.report_load_kPa"]
                                                                          : schema.find("shear.report_load_kPa")->defaultValue;
    over["shear.normal_loads_kPa"] = nlohmann::json::array({report});
  }
  over["run.preset"] = preset;
  over["run.threads"] = 1;
  over["run.reps"] = 1;
  if (schema.find("video.enabled")) over["video.enabled"] = false;
  return over;
}

namespace {

// The value of the lab's quantity from a rig result, in the lab's unit.
double convert(double v, const std::string& rigQuantity, const std::string& rigUnit, const Quantity& q) {
  if (q.rig == "tilting_box" && q.name == "tilt_angle") {
    const double deg = std::atan(v) * 180.0 / std::numbers::pi;
    return q.unit == "rad" ? deg * std::numbers::pi / 180.0 : deg;
  }
  static const std::map<std::string, double> toSi = {{"1", 1.0},   {"m", 1.0},     {"mm", 1e-3}, {"cm", 1e-2},
                                                      {"um", 1e-6}, {"deg", 1.0},   {"Pa", 1.0},  {"kPa", 1e3},
                                                      {"MPa", 1e6}, {"s", 1.0},     {"ms", 1e-3}, {"rad", 180.0 / std::numbers::pi}};
  auto a = toSi.find(rigUnit), b = toSi.find(q.unit);
  if (a == toSi.end() || b == toSi.end() || rigUnit == q.unit) return v;
  (void)rigQuantity;
  return v * a->second / b->second;
}

struct RunKey {
  std::string rig, settings;
  std::uint64_t seed;
  int reps = 1;  ///< replicates in this one run (> 1 for a batch)
  auto operator<=>(const RunKey&) const = default;
};

struct Cached {
  std::vector<double> values;  ///< one per replicate of the run
  std::string quantity, unit;
};

// A frozen soil bed is settled once per rig run (tens of seconds): such runs keep all their
// replicates in one run (the rig numbers replicate r with random seed + r, as a split run would).
// The shear box prepares a fresh sample for every replicate, so its replicates run as separate
// runs, in parallel over the jobs (same seeds, same values).
bool batched(const std::string& rig, const nlohmann::json& over) {
  if (rig == "piling_box") return true;
  return over.contains("run.bed") && over["run.bed"] == "frozen";
}

struct Memo {
  std::mutex mutex;
  std::map<RunKey, Cached> cache;
  std::filesystem::path file;  ///< RigSimulatorOptions::cacheFile (empty: memory only)
  nlohmann::json header;       ///< what a cache file must match to be used
  std::size_t saved = 0;       ///< entries in the file as last written
};

constexpr const char* cCacheFormat = "seedlab-rig-run-cache/1";

nlohmann::json cacheHeader(const RigSimulatorOptions& o) {
  return {{"format", cCacheFormat}, {"code_version", o.codeVersion}, {"preset", o.preset}, {"truth", o.truth}};
}

/// Reads the cache file into the memo; a missing file is an empty cache, one of another build (or
/// preset, or truth setting) is not used, and a broken one is an error naming it.
void loadCache(Memo& m, const RigSimulatorOptions& o) {
  m.file = o.cacheFile;
  m.header = cacheHeader(o);
  if (m.file.empty()) return;
  std::ifstream in(m.file);
  if (!in) return;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("runs") || !j["runs"].is_array())
    throw std::runtime_error(fmt::format("{}: not a rig-run cache ({}); move it away to start afresh", m.file.string(), cCacheFormat));
  for (const auto& [k, v] : m.header.items())
    if (!j.contains(k) || j[k] != v) {
      if (o.log)
        o.log(fmt::format("  {}: written with {} = {}, this run has {}: not used", m.file.string(), k,
                          j.contains(k) ? j[k].dump() : "nothing", v.dump()));
      return;
    }
  std::size_t entry = 0;
  try {
    for (const auto& r : j["runs"]) {
      RunKey key{r.at("rig").get<std::string>(), r.at("settings").get<std::string>(), r.at("seed").get<std::uint64_t>(),
                 r.at("reps").get<int>()};
      Cached c;
      for (const auto& v : r.at("values")) c.values.push_back(v.is_null() ? std::nan("") : v.get<double>());
      c.quantity = r.at("quantity").get<std::string>();
      c.unit = r.at("unit").get<std::string>();
      m.cache.emplace(std::move(key), std::move(c));
      ++entry;
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: runs[{}] is not a rig run ({}); move the file away to start afresh",
                                         m.file.string(), entry, e.what()));
  }
  m.saved = m.cache.size();
  if (o.log) o.log(fmt::format("  resumed {} finished rig runs from {}", m.saved, m.file.string()));
}

/// Rewrites the cache file if the memo grew (call with the memo's mutex held).
void saveCache(Memo& m) {
  if (m.file.empty() || m.cache.size() == m.saved) return;
  nlohmann::json j = m.header;
  j["runs"] = nlohmann::json::array();
  for (const auto& [k, c] : m.cache) {
    nlohmann::json vals = nlohmann::json::array();
    for (double v : c.values) vals.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr));
    j["runs"].push_back({{"rig", k.rig}, {"settings", k.settings}, {"seed", k.seed}, {"reps", k.reps}, {"values", vals},
                         {"quantity", c.quantity}, {"unit", c.unit}});
  }
  std::error_code ec;
  if (m.file.has_parent_path()) std::filesystem::create_directories(m.file.parent_path(), ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot create the folder: {}", m.file.parent_path().string(), ec.message()));
  if (auto ok = store::writeFileAtomic(m.file, j.dump() + "\n"); !ok) throw std::runtime_error(ok.error());
  m.saved = m.cache.size();
}

struct State {
  EffectCatalogue catalogue;
  RigSimulatorOptions opt;
  std::shared_ptr<RigSimulatorStats> stats;
  std::shared_ptr<Memo> memo;
};

std::atomic<long> gFolder{0};

Cached runOne(State& st, const RunKey& key, const nlohmann::json& overrides) {
  const rigs::RigInfo* info = rigs::findRig(key.rig);
  nlohmann::json o = overrides;
  o["run.random_seed"] = key.seed;
  o["run.reps"] = key.reps;
  if (!o.contains("data.materials") || (o["data.materials"].is_string() && o["data.materials"].get<std::string>().empty()))
    o["data.materials"] = (st.opt.dataDir / "paper" / "materials.json").string();
  auto params = rigs::resolveParams(schemaOf(key.rig), o, "gap model");
  if (!params) throw std::runtime_error(fmt::format("{}: {}", key.rig, params.error()));
  const fs::path base = st.opt.scratchDir.empty() ? fs::temp_directory_path() : st.opt.scratchDir;
  const fs::path dir = base / fmt::format("seedlab-gap-{}-{}", static_cast<long>(::getpid()), gFolder.fetch_add(1));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("rig simulator: cannot create {}: {}", dir.string(), ec.message()));
  auto silent = rigs::Progress::silent();
  rigs::RunContext ctx{.params = *params, .outDir = dir, .dataDir = st.opt.dataDir, .progress = &silent, .stop = st.opt.stop};
  const auto t0 = std::chrono::steady_clock::now();
  std::expected<rigs::RigResult, std::string> res = std::unexpected(std::string("not run"));
  try {
    res = info->make()->run(ctx);
  } catch (const rigs::Interrupted&) {
    res = std::unexpected(std::string("interrupted by the user"));
  } catch (const std::exception& e) {
    res = std::unexpected(std::string(e.what()));
  }
  fs::remove_all(dir, ec);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    std::lock_guard lock(st.memo->mutex);
    if (st.stats) {
      ++st.stats->runs;
      st.stats->runSeconds += secs;
    }
  }
  // The drop camera that sees no rebound (a rebound below its resolution, or between its frames)
  // reads H2 = 0, i.e. e = 0: what an observer of that video would write down.
  if (!res && key.rig == "drop_tower" && res.error().find("saw no rebound") != std::string::npos && !st.opt.truth) {
    std::lock_guard lock(st.memo->mutex);
    if (st.stats) ++st.stats->noRebound;
    return {std::vector<double>(static_cast<std::size_t>(key.reps), 0.0), "restitution", "1"};
  }
  // The tilting box that reaches its stop with every seed still in place: the operator writes
  // down the end of the box's range, mu >= tan(tilt.max_deg) (a censored reading, like the drop
  // camera's e = 0), so that a fit steers away from such parameters instead of stopping.
  if (!res && key.rig == "tilting_box" && res.error().find("no seed slipped up to tilt.max_deg") != std::string::npos &&
      !st.opt.truth) {
    std::lock_guard lock(st.memo->mutex);
    if (st.stats) ++st.stats->noSlip;
    const double maxDeg = params->real("tilt.max_deg");
    return {std::vector<double>(static_cast<std::size_t>(key.reps), std::tan(maxDeg * M_PI / 180.0)), "static_friction", "1"};
  }
  if (!res) throw std::runtime_error(fmt::format("{} (random seed {}): {}", key.rig, key.seed, res.error()));
  const auto& series = st.opt.truth ? res->truth : res->instrument;
  if (static_cast<int>(series.values.size()) != key.reps)
    throw std::runtime_error(fmt::format("{}: the run returned {} values for {} replicates", key.rig, series.values.size(), key.reps));
  return {series.values, res->quantity, res->unit};
}

std::vector<SimResult> simulate(State& st, const Model& m, const std::vector<Quantity>& qs, std::uint64_t seed) {
  auto cfg = composeConfig(m, st.catalogue);
  if (!cfg) throw std::runtime_error(cfg.error());
  int reps = st.opt.defaultReps;
  if (cfg->contains("run.reps") && (*cfg)["run.reps"].is_number()) reps = (*cfg)["run.reps"].get<int>();
  reps = std::max(1, reps);
  // Seeds within the schema's range (2^53 - 1).
  const std::uint64_t base = seed % 4503599627370496ULL;
  struct Job {
    std::size_t q;
    int rep;
    RunKey key;
    nlohmann::json overrides;
  };
  // got[q][r]: the run holding replicate r of quantity q, and the index of the value in it.
  std::vector<std::vector<std::pair<Cached, std::size_t>>> got(qs.size(), std::vector<std::pair<Cached, std::size_t>>(static_cast<std::size_t>(reps)));
  std::vector<Job> todo;
  long hits = 0;
  // Each rig gets the settings of the effects that declare it (composeConfig with the rig): a rig
  // an effect does not declare hits the cache of the baseline's runs (the shear box, which no
  // effect declares, runs once per diagnosis).
  std::map<std::string, nlohmann::json> cfgOfRig;
  auto configFor = [&](const std::string& rig) -> const nlohmann::json& {
    if (auto it = cfgOfRig.find(rig); it != cfgOfRig.end()) return it->second;
    auto c = composeConfig(m, st.catalogue, rig);
    if (!c) throw std::runtime_error(c.error());
    return cfgOfRig.emplace(rig, std::move(*c)).first->second;
  };
  for (std::size_t i = 0; i < qs.size(); ++i) {
    auto over = rigOverrides(configFor(qs[i].rig), qs[i], st.opt.preset);
    if (!over) throw std::runtime_error(over.error());
    const std::string settings = over->dump();
    const bool batch = batched(qs[i].rig, *over);
    for (int r = 0; r < (batch ? 1 : reps); ++r) {
      Job j{i, r, RunKey{qs[i].rig, settings, base + static_cast<std::uint64_t>(r), batch ? reps : 1}, *over};
      std::lock_guard lock(st.memo->mutex);
      if (auto it = st.memo->cache.find(j.key); it != st.memo->cache.end()) {
        for (int k = 0; k < j.key.reps; ++k) got[i][static_cast<std::size_t>(r + k)] = {it->second, static_cast<std::size_t>(k)};
        hits += j.key.reps;
      } else {
        todo.push_back(std::move(j));
      }
    }
  }
  // Identical runs asked twice in one call (two quantities with the same settings) run once.
  std::map<RunKey, std::size_t> unique;
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < todo.size(); ++k)
    if (unique.emplace(todo[k].key, k).second) order.push_back(k);
  std::vector<Cached> out(todo.size());
  std::vector<std::string> errors(todo.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t n = next.fetch_add(1); n < order.size(); n = next.fetch_add(1)) {
      const std::size_t k = order[n];
      const auto t0 = std::chrono::steady_clock::now();
      try {
        out[k] = runOne(st, todo[k].key, todo[k].overrides);
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
      // A slow rig (the shear box, the piling box) gets its own line, so that a long call shows progress.
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (st.opt.log && secs > cSlowRunLog)
        st.opt.log(fmt::format("  ran {} for {} ({} rep{}) in {:.0f} s", todo[k].key.rig, qs[todo[k].q].key(),
                               todo[k].key.reps, todo[k].key.reps == 1 ? "" : "s", secs));
    }
  };
  const int threads = std::max(1, std::min<int>(st.opt.jobs, static_cast<int>(order.size())));
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::jthread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  }
  {
    // The runs that finished are kept (and saved) even when another run of this call failed or
    // was interrupted: a rerun does not repeat them.
    std::lock_guard lock(st.memo->mutex);
    for (std::size_t k : order)
      if (errors[k].empty()) st.memo->cache[todo[k].key] = out[k];
    saveCache(*st.memo);
  }
  for (std::size_t k : order)
    if (!errors[k].empty()) throw std::runtime_error(errors[k]);
  {
    std::lock_guard lock(st.memo->mutex);
    for (std::size_t k = 0; k < todo.size(); ++k) {
      const std::size_t src = unique.at(todo[k].key);
      for (int n = 0; n < todo[k].key.reps; ++n)
        got[todo[k].q][static_cast<std::size_t>(todo[k].rep + n)] = {out[src], static_cast<std::size_t>(n)};
    }
    if (st.stats) {
      ++st.stats->calls;
      st.stats->cacheHits += hits;
    }
  }
  std::vector<SimResult> res(qs.size());
  for (std::size_t i = 0; i < qs.size(); ++i) {
    for (const auto& [c, k] : got[i]) res[i].values.push_back(convert(c.values.at(k), c.quantity, c.unit, qs[i]));
    res[i].summarise();
  }
  if (st.opt.log)
    st.opt.log(fmt::format("  simulated {} ({} quantities x {} reps: {} rig runs, {} cached)", m.label(), qs.size(), reps,
                           order.size(), hits + static_cast<long>(todo.size() - order.size())));
  return res;
}

Simulator makeSimulator(const EffectCatalogue& catalogue, const RigSimulatorOptions& options,
                        std::shared_ptr<RigSimulatorStats> stats, std::shared_ptr<Memo> memo) {
  auto st = std::make_shared<State>();
  st->catalogue = catalogue;
  st->opt = options;
  st->stats = std::move(stats);
  st->memo = std::move(memo);
  return [st](const Model& m, const std::vector<Quantity>& qs, std::uint64_t seed) { return simulate(*st, m, qs, seed); };
}

}  // namespace

Simulator makeRigSimulator(const EffectCatalogue& catalogue, const RigSimulatorOptions& options,
                           std::shared_ptr<RigSimulatorStats> stats) {
  auto memo = std::make_shared<Memo>();
  loadCache(*memo, options);
  return makeSimulator(catalogue, options, std::move(stats), std::move(memo));
}

SimulatorFactory rigSimulatorFactory(const EffectCatalogue& catalogue, const RigSimulatorOptions& options,
                                     std::shared_ptr<RigSimulatorStats> stats, bool shareCache) {
  // Each simulator of its own would rewrite one file with its own runs: a cache file needs the
  // shared memo.
  if (!shareCache && !options.cacheFile.empty())
    throw std::invalid_argument("rigSimulatorFactory: a cache file needs shareCache = true");
  std::shared_ptr<Memo> memo;
  if (shareCache) {
    memo = std::make_shared<Memo>();
    loadCache(*memo, options);
  }
  return [catalogue, options, stats, memo] {
    return makeSimulator(catalogue, options, stats, memo ? memo : std::make_shared<Memo>());
  };
}

}  // namespace dem::gap
