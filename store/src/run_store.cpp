// SQLite run store. Rationale: WAL journal + one transaction per write means a SIGKILL at any
// instant leaves either the old or the new state of a record, never a torn one; and a run that
// was killed is recognisable because its recorded process (pid + start ticks) no longer exists.
#include "store/run_store.hpp"

#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

namespace dem::store {

namespace {

constexpr int cBusyTimeoutMs = 10000;

const char* const cSchema = R"sql(
CREATE TABLE IF NOT EXISTS runs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  rig TEXT NOT NULL,
  params TEXT NOT NULL,
  seed INTEGER NOT NULL,
  code_version TEXT NOT NULL,
  started_at TEXT NOT NULL,
  ended_at TEXT,
  status TEXT NOT NULL CHECK (status IN ('running','done','failed','interrupted')),
  measured TEXT,
  files TEXT,
  out_dir TEXT,
  campaign TEXT NOT NULL DEFAULT '',
  point_key TEXT NOT NULL DEFAULT '',
  message TEXT NOT NULL DEFAULT '',
  pid INTEGER NOT NULL,
  pid_start INTEGER NOT NULL
);
CREATE INDEX IF NOT EXISTS runs_campaign ON runs(campaign, point_key);
CREATE INDEX IF NOT EXISTS runs_rig ON runs(rig);
)sql";

std::string sqliteError(sqlite3* db, const std::string& what) {
  return fmt::format("run store: {}: {}", what, db ? sqlite3_errmsg(db) : "no database");
}

/// RAII prepared statement.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : mDb(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &mStmt, nullptr) != SQLITE_OK) mStmt = nullptr;
  }
  ~Statement() { sqlite3_finalize(mStmt); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return mStmt != nullptr; }
  sqlite3_stmt* get() { return mStmt; }
  void bind(int i, const std::string& s) { sqlite3_bind_text(mStmt, i, s.c_str(), -1, SQLITE_TRANSIENT); }
  void bind(int i, std::int64_t v) { sqlite3_bind_int64(mStmt, i, v); }
  int step() { return sqlite3_step(mStmt); }
  std::string text(int col) {
    auto p = sqlite3_column_text(mStmt, col);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
  }
  std::int64_t integer(int col) { return sqlite3_column_int64(mStmt, col); }

 private:
  sqlite3* mDb;
  sqlite3_stmt* mStmt = nullptr;
};

nlohmann::json parseJsonOr(const std::string& s, nlohmann::json fallback) {
  if (s.empty()) return fallback;
  auto j = nlohmann::json::parse(s, nullptr, false);
  return j.is_discarded() ? fallback : j;
}

}  // namespace

const char* toString(RunStatus s) {
  switch (s) {
    case RunStatus::Running: return "running";
    case RunStatus::Done: return "done";
    case RunStatus::Failed: return "failed";
    case RunStatus::Interrupted: return "interrupted";
  }
  return "unknown";
}

std::optional<RunStatus> parseRunStatus(const std::string& s) {
  for (auto st : {RunStatus::Running, RunStatus::Done, RunStatus::Failed, RunStatus::Interrupted})
    if (s == toString(st)) return st;
  return std::nullopt;
}

std::string utcNow() {
  using namespace std::chrono;
  auto now = system_clock::now();
  auto secs = system_clock::to_time_t(now);
  auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return fmt::format("{}.{:03d}Z", buf, ms);
}

namespace {
std::int64_t startTicksOf(const std::string& statPath) {
  std::ifstream in(statPath);
  std::string line;
  if (!std::getline(in, line)) return -1;
  // Field 22 (starttime); the command name (field 2) may contain spaces, so skip past ')'.
  auto close = line.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  for (int i = 3; i <= 22; ++i) {
    if (!(rest >> field)) return -1;
  }
  return std::stoll(field);
}
}  // namespace

std::int64_t selfStartTicks() { return startTicksOf("/proc/self/stat"); }

bool processAlive(std::int64_t pid, std::int64_t startTicks) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  if (startTicks <= 0) return true;
  auto ticks = startTicksOf(fmt::format("/proc/{}/stat", pid));
  if (ticks < 0) return false;
  // A zombie (killed, not yet reaped) is not alive for our purpose.
  std::ifstream in(fmt::format("/proc/{}/stat", pid));
  std::string line;
  std::getline(in, line);
  auto close = line.rfind(')');
  if (close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z') return false;
  return ticks == startTicks;
}

struct RunStore::Impl {
  sqlite3* db = nullptr;
  ~Impl() {
    if (db) sqlite3_close(db);
  }
  std::expected<void, std::string> exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = fmt::format("run store: {}", err ? err : "error");
      sqlite3_free(err);
      return std::unexpected(msg);
    }
    return {};
  }
};

RunStore::RunStore(std::unique_ptr<Impl> impl, std::string path)
    : mImpl(std::move(impl)), mPath(std::move(path)) {}
RunStore::RunStore(RunStore&&) noexcept = default;
RunStore& RunStore::operator=(RunStore&&) noexcept = default;
RunStore::~RunStore() = default;

std::expected<RunStore, std::string> RunStore::open(const std::string& path) {
  std::error_code ec;
  auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) return std::unexpected(fmt::format("run store: cannot create folder '{}': {}", parent.string(), ec.message()));
  auto impl = std::make_unique<Impl>();
  if (sqlite3_open_v2(path.c_str(), &impl->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
    return std::unexpected(sqliteError(impl->db, fmt::format("cannot open '{}'", path)));
  sqlite3_busy_timeout(impl->db, cBusyTimeoutMs);
  // Connections that open a new database at the same moment (a sweep's or a campaign's workers)
  // race to switch it to WAL and create the tables. SQLite answers one of them SQLITE_BUSY at
  // once, without its busy handler, where waiting could deadlock; that connection holds no lock
  // then, so it tries again, for at most the busy timeout.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(cBusyTimeoutMs);
  for (;;) {
    auto r = impl->exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL;");
    if (r) r = impl->exec(cSchema);
    if (r) break;
    const int code = sqlite3_errcode(impl->db) & 0xff;
    if ((code != SQLITE_BUSY && code != SQLITE_LOCKED) || std::chrono::steady_clock::now() > deadline)
      return std::unexpected(r.error() + " (in '" + path + "')");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return RunStore(std::move(impl), path);
}

std::expected<std::int64_t, std::string> RunStore::begin(const NewRun& run) {
  Statement st(mImpl->db,
               "INSERT INTO runs (rig, params, seed, code_version, started_at, status, out_dir, campaign, "
               "point_key, pid, pid_start) VALUES (?,?,?,?,?,'running',?,?,?,?,?)");
  if (!st.ok()) return std::unexpected(sqliteError(mImpl->db, "prepare insert"));
  st.bind(1, run.rig);
  st.bind(2, run.params.dump());
  st.bind(3, static_cast<std::int64_t>(run.seed));
  st.bind(4, run.codeVersion);
  st.bind(5, utcNow());
  st.bind(6, run.outDir);
  st.bind(7, run.campaign);
  st.bind(8, run.pointKey);
  st.bind(9, static_cast<std::int64_t>(::getpid()));
  st.bind(10, selfStartTicks());
  if (st.step() != SQLITE_DONE) return std::unexpected(sqliteError(mImpl->db, "insert run"));
  return sqlite3_last_insert_rowid(mImpl->db);
}

std::expected<void, std::string> RunStore::finish(std::int64_t id, RunStatus status, const nlohmann::json& measured,
                                                  const std::vector<std::string>& files, const std::string& message) {
  Statement st(mImpl->db,
               "UPDATE runs SET status=?, ended_at=?, measured=?, files=?, message=? WHERE id=?");
  if (!st.ok()) return std::unexpected(sqliteError(mImpl->db, "prepare update"));
  st.bind(1, std::string(toString(status)));
  st.bind(2, utcNow());
  st.bind(3, measured.dump());
  st.bind(4, nlohmann::json(files).dump());
  st.bind(5, message);
  st.bind(6, id);
  if (st.step() != SQLITE_DONE) return std::unexpected(sqliteError(mImpl->db, "update run"));
  if (sqlite3_changes(mImpl->db) != 1) return std::unexpected(fmt::format("run store: no run with id {}", id));
  return {};
}

std::expected<int, std::string> RunStore::relocate(const std::string& from, const std::string& to) {
  auto all = list();
  if (!all) return std::unexpected(all.error());
  if (auto r = mImpl->exec("BEGIN IMMEDIATE"); !r) return std::unexpected(r.error());
  int moved = 0;
  for (const auto& rec : *all) {
    if (rec.outDir != from) continue;
    std::vector<std::string> files;
    for (const auto& f : rec.files)
      files.push_back(f.rfind(from + "/", 0) == 0 ? to + f.substr(from.size()) : f);
    Statement st(mImpl->db, "UPDATE runs SET out_dir=?, files=? WHERE id=?");
    if (!st.ok()) {
      (void)mImpl->exec("ROLLBACK");
      return std::unexpected(sqliteError(mImpl->db, "prepare relocate"));
    }
    st.bind(1, to);
    st.bind(2, nlohmann::json(files).dump());
    st.bind(3, rec.id);
    if (st.step() != SQLITE_DONE) {
      auto e = sqliteError(mImpl->db, "relocate run");
      (void)mImpl->exec("ROLLBACK");
      return std::unexpected(e);
    }
    ++moved;
  }
  if (auto r = mImpl->exec("COMMIT"); !r) return std::unexpected(r.error());
  return moved;
}

namespace {
const char* const cSelect =
    "SELECT id, rig, params, seed, code_version, started_at, ended_at, status, measured, files, out_dir, "
    "campaign, point_key, message, pid, pid_start FROM runs";

RunRecord readRow(Statement& st) {
  RunRecord r;
  r.id = st.integer(0);
  r.rig = st.text(1);
  r.params = parseJsonOr(st.text(2), nlohmann::json::object());
  r.seed = static_cast<std::uint64_t>(st.integer(3));
  r.codeVersion = st.text(4);
  r.startedAt = st.text(5);
  r.endedAt = st.text(6);
  r.status = parseRunStatus(st.text(7)).value_or(RunStatus::Failed);
  r.measured = parseJsonOr(st.text(8), nullptr);
  auto files = parseJsonOr(st.text(9), nlohmann::json::array());
  for (auto& f : files) r.files.push_back(f.get<std::string>());
  r.outDir = st.text(10);
  r.campaign = st.text(11);
  r.pointKey = st.text(12);
  r.message = st.text(13);
  r.pid = st.integer(14);
  r.pidStartTicks = st.integer(15);
  r.processAlive = r.status == RunStatus::Running && processAlive(r.pid, r.pidStartTicks);
  return r;
}
}  // namespace

std::expected<std::vector<RunRecord>, std::string> RunStore::list(const RunFilter& f) const {
  std::string sql = std::string(cSelect) +
                    " WHERE (?1 = '' OR rig = ?1) AND (?2 = '' OR campaign = ?2) AND (?3 = '' OR point_key = ?3)"
                    " ORDER BY id DESC";
  Statement st(mImpl->db, sql.c_str());
  if (!st.ok()) return std::unexpected(sqliteError(mImpl->db, "prepare list"));
  st.bind(1, f.rig);
  st.bind(2, f.campaign);
  st.bind(3, f.pointKey);
  std::vector<RunRecord> out;
  int rc;
  while ((rc = st.step()) == SQLITE_ROW) {
    auto r = readRow(st);
    if (f.status && r.effectiveStatus() != *f.status) continue;
    out.push_back(std::move(r));
    if (f.limit > 0 && static_cast<std::int64_t>(out.size()) >= f.limit) break;
  }
  if (rc != SQLITE_DONE && rc != SQLITE_ROW) return std::unexpected(sqliteError(mImpl->db, "list runs"));
  return out;
}

std::expected<RunRecord, std::string> RunStore::get(std::int64_t id) const {
  std::string sql = std::string(cSelect) + " WHERE id = ?";
  Statement st(mImpl->db, sql.c_str());
  if (!st.ok()) return std::unexpected(sqliteError(mImpl->db, "prepare get"));
  st.bind(1, id);
  if (st.step() != SQLITE_ROW) return std::unexpected(fmt::format("run store: no run with id {}", id));
  return readRow(st);
}

std::expected<int, std::string> RunStore::reapDead() {
  auto running = list({.rig = {}, .status = RunStatus::Interrupted, .campaign = {}, .pointKey = {}, .limit = 0});
  if (!running) return std::unexpected(running.error());
  int n = 0;
  for (const auto& r : *running) {
    if (r.status != RunStatus::Running) continue;
    if (auto ok = finish(r.id, RunStatus::Interrupted, nullptr, r.files, "process ended without finishing the run"); !ok)
      return std::unexpected(ok.error());
    ++n;
  }
  return n;
}

std::string RunStore::integrityCheck() const {
  Statement st(mImpl->db, "PRAGMA integrity_check");
  if (!st.ok()) return sqliteError(mImpl->db, "integrity check");
  std::string out;
  while (st.step() == SQLITE_ROW) out += (out.empty() ? "" : "; ") + st.text(0);
  return out;
}

}  // namespace dem::store
