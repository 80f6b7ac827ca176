#pragma once
/// Running a LIGGGHTS case through mpirun and reading its dumps back.
#include <atomic>
#include <cstdint>
#include <expected>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/types.hpp"
#include "rigs/progress.hpp"

namespace dem::liggghts {

/// How to launch LIGGGHTS.
struct LaunchOptions {
  int np = 1;                      ///< MPI ranks (mpirun -np)
  std::string mpiArgs;             ///< extra mpirun arguments, split at spaces (e.g. "--oversubscribe --bind-to core")
  std::string hostfile;            ///< mpirun --hostfile (empty = none)
  std::string mpirun = "mpirun";   ///< mpirun executable (PATH lookup)
  std::string executable = "liggghts";  ///< LIGGGHTS executable (PATH lookup)
  bool allowApprox = false;        ///< map JKR onto sjkr instead of refusing (marks the result approximate)
};

/// The full path of an executable found on PATH (or the name itself if it contains a '/' and
/// exists); empty if not found.
std::string findExecutable(const std::string& name);

/// The mpirun command line (argv) for an input file in `caseDir`.
std::vector<std::string> mpirunCommand(const LaunchOptions& o, const std::string& inputFile, const std::string& logFile);

/// What a run did.
struct RunReport {
  std::int64_t lastStep = 0;        ///< last thermo step seen
  double wallSeconds = 0.0;
  std::vector<std::string> command;
  std::string tail;                 ///< the last lines of the screen output
};

/// Runs mpirun in `caseDir` (OMPI_ALLOW_RUN_AS_ROOT and _CONFIRM set for the child), reporting
/// the thermo step count as progress (simulated time = step x dt, of totalTime). The screen
/// output goes to caseDir/screen.txt. A non-zero exit is an error with LIGGGHTS's ERROR line
/// and the tail of the output. `stop` set: the child is terminated and rigs::Interrupted thrown.
std::expected<RunReport, std::string> runCase(const std::filesystem::path& caseDir, const std::string& inputFile,
                                              const LaunchOptions& o, double dt, double totalTime,
                                              rigs::Progress& progress, const std::atomic<bool>* stop);

/// One atom of a dump snapshot.
struct DumpAtom {
  long id = 0;
  int type = 0;
  Vec3 x = Vec3::Zero(), v = Vec3::Zero();
  Vec3 omega = Vec3::Zero();  ///< angular velocity, when the dump has omegax omegay omegaz (else zero)
  double radius = 0.0;
};
/// One snapshot (atoms sorted by id).
struct DumpSnapshot {
  std::int64_t step = 0;
  std::vector<DumpAtom> atoms;
};
/// Reads a text "dump custom" file with (at least) the columns id type x y z vx vy vz radius,
/// and omegax omegay omegaz if present. Snapshots without atoms are skipped.
std::expected<std::vector<DumpSnapshot>, std::string> readDump(const std::filesystem::path& path);

/// Rigid-body state fitted to element spheres: centre of mass and orientation (Kabsch fit of
/// body-frame coordinates `body` to world positions), velocity of the centre of mass and
/// angular velocity (least squares of v_i = V + w x r_i).
struct RigidFit {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();
  Vec3 velocity = Vec3::Zero(), angularVelocity = Vec3::Zero();
  double residual = 0.0;  ///< RMS position misfit (unit: m)
};
RigidFit fitRigid(const std::vector<Vec3>& body, const std::vector<Vec3>& x, const std::vector<Vec3>& v);

/// The one seed (atom type 1) of a dump snapshot: its element spheres in atom order and the
/// rigid fit of the template's body coordinates to them (a lone sphere keeps its dumped spin).
struct SeedSnapshot {
  std::vector<Vec3> centres;
  std::vector<double> radii;
  RigidFit fit;
};
/// Errors when spheres are missing (`lostWhere` says where they leave the domain) or do not fit
/// the template (atom order differs from it).
std::expected<SeedSnapshot, std::string> seedSnapshot(const DumpSnapshot& s, const std::vector<Vec3>& bodyCoords,
                                                      const std::string& lostWhere);

}  // namespace dem::liggghts
