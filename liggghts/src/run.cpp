// Launching LIGGGHTS through mpirun (posix_spawn, output through a pipe for the progress line)
// and reading its text dumps back.
#include "liggghts/run.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "rigs/rig.hpp"

extern char** environ;

namespace dem::liggghts {

namespace fs = std::filesystem;

std::string findExecutable(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : std::string();
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return {};
}

std::vector<std::string> mpirunCommand(const LaunchOptions& o, const std::string& inputFile, const std::string& logFile) {
  std::vector<std::string> argv = {o.mpirun, "-np", std::to_string(o.np)};
  if (!o.hostfile.empty()) {
    argv.push_back("--hostfile");
    argv.push_back(fs::absolute(o.hostfile).string());
  }
  std::stringstream extra(o.mpiArgs);
  for (std::string a; extra >> a;) argv.push_back(a);
  for (const char* a : {"-in", inputFile.c_str(), "-log", logFile.c_str(), "-echo", "none"}) argv.emplace_back(a);
  argv.insert(argv.end() - 6, o.executable);
  return argv;
}

namespace {

/// A thermo data line: the first field is the step (an integer), then numbers.
bool thermoStep(const std::string& line, std::int64_t& step) {
  std::istringstream is(line);
  std::string first;
  if (!(is >> first)) return false;
  if (first.empty() || first.find_first_not_of("0123456789") != std::string::npos) return false;
  double x;
  if (!(is >> x)) return false;
  step = std::stoll(first);
  return true;
}

}  // namespace

std::expected<RunReport, std::string> runCase(const fs::path& caseDir, const std::string& inputFile,
                                              const LaunchOptions& o, double dt, double totalTime,
                                              rigs::Progress& progress, const std::atomic<bool>* stop) {
  RunReport rep;
  if (o.np < 1) return std::unexpected(fmt::format("--np {}: needs at least 1 MPI rank", o.np));
  const std::string mpirun = findExecutable(o.mpirun);
  if (mpirun.empty())
    return std::unexpected(fmt::format("'{}' is not on PATH (install openmpi-bin: scripts/install-deps.sh)", o.mpirun));
  const std::string exe = findExecutable(o.executable);
  if (exe.empty())
    return std::unexpected(fmt::format("'{}' is not on PATH (install the Debian package liggghts: scripts/install-deps.sh)",
                                       o.executable));
  if (!o.hostfile.empty() && !fs::exists(o.hostfile))
    return std::unexpected(fmt::format("--hostfile '{}' does not exist", o.hostfile));
  LaunchOptions lo = o;
  lo.mpirun = mpirun;
  lo.executable = exe;
  rep.command = mpirunCommand(lo, inputFile, "log.liggghts");

  int fds[2];
  if (::pipe(fds) != 0) return std::unexpected(fmt::format("pipe: {}", std::strerror(errno)));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  const std::string devnull = "/dev/null";
  posix_spawn_file_actions_addopen(&fa, 0, devnull.c_str(), O_RDONLY, 0);
  // The child runs in the case folder: chdir through a wrapper-free route (cwd of the child).
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    std::string s(*e);
    if (s.rfind("OMPI_ALLOW_RUN_AS_ROOT", 0) == 0) continue;
    env.push_back(std::move(s));
  }
  env.emplace_back("OMPI_ALLOW_RUN_AS_ROOT=1");
  env.emplace_back("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1");
  std::vector<char*> envp, argv;
  for (auto& s : env) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> args = {"/bin/sh", "-c", "cd \"$0\" && exec \"$@\"", fs::absolute(caseDir).string()};
  args.insert(args.end(), rep.command.begin(), rep.command.end());
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = ::posix_spawn(&pid, "/bin/sh", &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    return std::unexpected(fmt::format("cannot start {}: {}", mpirun, std::strerror(rc)));
  }

  std::ofstream screen(caseDir / "screen.txt");
  std::deque<std::string> tail;
  std::string errorLine, buf;
  char chunk[4096];
  progress.start(fmt::format("liggghts -np {}", o.np), totalTime);
  bool interrupted = false;
  for (;;) {
    if (stop && stop->load(std::memory_order_relaxed) && !interrupted) {
      interrupted = true;
      ::kill(pid, SIGTERM);
    }
    const ssize_t got = ::read(fds[0], chunk, sizeof chunk);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    buf.append(chunk, static_cast<std::size_t>(got));
    for (std::size_t nl; (nl = buf.find('\n')) != std::string::npos;) {
      std::string line = buf.substr(0, nl);
      buf.erase(0, nl + 1);
      screen << line << "\n";
      if (line.rfind("ERROR", 0) == 0 && errorLine.empty()) errorLine = line;
      std::int64_t step = 0;
      if (thermoStep(line, step)) {
        rep.lastStep = std::max(rep.lastStep, step);
        progress.update(static_cast<double>(step) * dt, step);
      }
      tail.push_back(std::move(line));
      if (tail.size() > 15) tail.pop_front();
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  rep.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish(fmt::format("liggghts done in {:.1f} s", rep.wallSeconds));
  for (const auto& l : tail) rep.tail += l + "\n";
  if (interrupted) throw rigs::Interrupted{};
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !errorLine.empty())
    return std::unexpected(fmt::format("LIGGGHTS failed in {} ({}): {}\n--- last lines of screen.txt ---\n{}",
                                       caseDir.string(),
                                       WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                                         : std::string("killed by a signal"),
                                       errorLine.empty() ? std::string("no ERROR line") : errorLine, rep.tail));
  return rep;
}

std::expected<std::vector<DumpSnapshot>, std::string> readDump(const fs::path& path) {
  std::ifstream f(path);
  if (!f) return std::unexpected(fmt::format("cannot read LIGGGHTS dump '{}'", path.string()));
  std::vector<DumpSnapshot> out;
  std::string line;
  std::int64_t step = 0;
  long count = 0;
  long lineNo = 0;
  auto bad = [&](const std::string& what) {
    return std::unexpected(fmt::format("{}:{}: {}", path.string(), lineNo, what));
  };
  while (std::getline(f, line)) {
    ++lineNo;
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      if (!std::getline(f, line)) return bad("missing time step");
      ++lineNo;
      step = std::stoll(line);
    } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      if (!std::getline(f, line)) return bad("missing atom count");
      ++lineNo;
      count = std::stol(line);
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      std::istringstream hs(line.substr(11));
      std::map<std::string, int> col;
      int k = 0;
      for (std::string c; hs >> c;) col[c] = k++;
      for (const char* c : {"id", "type", "x", "y", "z", "vx", "vy", "vz", "radius"})
        if (!col.contains(c)) return bad(fmt::format("dump has no column '{}'", c));
      const bool hasOmega = col.contains("omegax") && col.contains("omegay") && col.contains("omegaz");
      DumpSnapshot snap;
      snap.step = step;
      std::vector<double> v(static_cast<std::size_t>(k));
      for (long i = 0; i < count; ++i) {
        if (!std::getline(f, line)) return bad("truncated snapshot");
        ++lineNo;
        std::istringstream ls(line);
        for (auto& x : v)
          if (!(ls >> x)) return bad("short atom line");
        auto at = [&](const char* c) { return v[static_cast<std::size_t>(col[c])]; };
        DumpAtom a;
        a.id = static_cast<long>(at("id"));
        a.type = static_cast<int>(at("type"));
        a.x = Vec3(at("x"), at("y"), at("z"));
        a.v = Vec3(at("vx"), at("vy"), at("vz"));
        a.radius = at("radius");
        if (hasOmega) a.omega = Vec3(at("omegax"), at("omegay"), at("omegaz"));
        snap.atoms.push_back(a);
      }
      std::sort(snap.atoms.begin(), snap.atoms.end(), [](const DumpAtom& a, const DumpAtom& b) { return a.id < b.id; });
      if (!snap.atoms.empty()) out.push_back(std::move(snap));
    }
  }
  return out;
}

RigidFit fitRigid(const std::vector<Vec3>& body, const std::vector<Vec3>& x, const std::vector<Vec3>& v) {
  RigidFit fit;
  const std::size_t n = x.size();
  if (n == 0) return fit;
  Vec3 cb = Vec3::Zero(), cx = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) cb += body[i], cx += x[i];
  cb /= static_cast<double>(n);
  cx /= static_cast<double>(n);
  Mat3 rot = Mat3::Identity();
  if (n >= 2) {
    Mat3 h = Mat3::Zero();
    for (std::size_t i = 0; i < n; ++i) h += (body[i] - cb) * (x[i] - cx).transpose();
    Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 d = Mat3::Identity();
    d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    rot = svd.matrixV() * d * svd.matrixU().transpose();
  }
  fit.position = cx - rot * cb;
  fit.orientation = Quat(rot);
  double r2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) r2 += (fit.position + rot * body[i] - x[i]).squaredNorm();
  fit.residual = std::sqrt(r2 / static_cast<double>(n));
  if (n == 1) {
    fit.velocity = v[0];
    return fit;
  }
  // v_i = V + w x r_i = V - [r_i]x w: least squares over (V, w).
  Eigen::MatrixXd a(3 * static_cast<Eigen::Index>(n), 6);
  Eigen::VectorXd b(3 * static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r = x[i] - fit.position;
    Mat3 skew;
    skew << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    const auto row = 3 * static_cast<Eigen::Index>(i);
    a.block<3, 3>(row, 0) = Mat3::Identity();
    a.block<3, 3>(row, 3) = -skew;
    b.segment<3>(row) = v[i];
  }
  const Eigen::VectorXd sol = a.colPivHouseholderQr().solve(b);
  fit.velocity = sol.head<3>();
  fit.angularVelocity = sol.tail<3>();
  return fit;
}

std::expected<SeedSnapshot, std::string> seedSnapshot(const DumpSnapshot& s, const std::vector<Vec3>& bodyCoords,
                                                      const std::string& lostWhere) {
  SeedSnapshot st;
  std::vector<Vec3> v;
  Vec3 omega = Vec3::Zero();
  for (const auto& a : s.atoms) {
    if (a.type != 1) continue;
    st.centres.push_back(a.x);
    st.radii.push_back(a.radius);
    v.push_back(a.v);
    omega = a.omega;
  }
  if (st.centres.size() != bodyCoords.size())
    return std::unexpected(fmt::format("LIGGGHTS dump at step {}: {} seed spheres, expected {} (spheres that leave the "
                                       "domain, i.e. {}, are lost)",
                                       s.step, st.centres.size(), bodyCoords.size(), lostWhere));
  st.fit = fitRigid(bodyCoords, st.centres, v);
  if (st.fit.residual > 1e-6)
    return std::unexpected(fmt::format("LIGGGHTS dump at step {}: the seed's spheres do not fit the template "
                                       "(RMS misfit {:.3g} m): atom order differs from the template's",
                                       s.step, st.fit.residual));
  if (st.centres.size() == 1) st.fit.angularVelocity = omega;  // a lone sphere: its own spin (dumped)
  return st;
}

}  // namespace dem::liggghts
