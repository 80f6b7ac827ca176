#pragma once
/// The rigs that run on LIGGGHTS (`seedlab run RIG --engine liggghts`). Each keeps its rig's
/// schema and result.json layout; the engine is named "liggghts 3.8" in result.json.
#include <expected>
#include <memory>
#include <string>

#include "liggghts/run.hpp"
#include "rigs/rig.hpp"

namespace dem::liggghts {

/// The drop tower on LIGGGHTS: the same seed, pose, materials and camera as rigs::DropTower; the
/// seed's states are read back from LIGGGHTS's dumps and rendered and tracked by the same
/// instrument. run.bed = plane only (a frozen bed is refused for now).
class DropTowerLiggghts final : public rigs::Rig {
 public:
  explicit DropTowerLiggghts(LaunchOptions options) : mOptions(std::move(options)) {}
  rigs::ParamSchema schema() const override;
  std::expected<rigs::RigResult, std::string> run(rigs::RunContext& ctx) override;

 private:
  LaunchOptions mOptions;
};

/// The 45 degree ramp on LIGGGHTS: the same seed, release pose, materials, rest detector and
/// ruler as rigs::Ramp45 (rigs/ramp_instrument.hpp), the incline and the floor as STL quads; the
/// seed's states are read back from LIGGGHTS's dumps. run.bed = plane only (a frozen bed is
/// refused for now). Writes ramp_path.csv and the case under liggghts/rep<k>/.
class RampLiggghts final : public rigs::Rig {
 public:
  explicit RampLiggghts(LaunchOptions options) : mOptions(std::move(options)) {}
  rigs::ParamSchema schema() const override;
  std::expected<rigs::RigResult, std::string> run(rigs::RunContext& ctx) override;

 private:
  LaunchOptions mOptions;
};

/// The tilting box on LIGGGHTS: the same settings, box, seeds and poses as rigs::TiltingBox
/// (rigs/tilt_instrument.hpp), the bed and the side walls as STL meshes turned by fix move/mesh
/// about the pivot; the seeds' centres of mass are fitted to the dumped element spheres at the
/// camera's frames and read by the same SlipDetector and Inclinometer. No contact forces are read
/// back, so the truth is NaN. run.bed = plane only. Writes tilt.csv and the case under
/// liggghts/rep<k>/.
class TiltLiggghts final : public rigs::Rig {
 public:
  explicit TiltLiggghts(LaunchOptions options) : mOptions(std::move(options)) {}
  rigs::ParamSchema schema() const override;
  std::expected<rigs::RigResult, std::string> run(rigs::RunContext& ctx) override;

 private:
  LaunchOptions mOptions;
};

/// The piling box on LIGGGHTS: the same settings, materials, frozen soil bed, seeds and heap
/// instrument as rigs::PilingBox (rigs/piling_instrument.hpp); the bed's spheres are atoms that
/// no integrator moves (density x 1e6: m* of a seed-bed contact = the seed's), the box's walls and
/// the insert plate are STL meshes (the plate lifted by fix move/mesh), the seeds atoms (spheres)
/// or one multisphere template each (clumps). The final dump is photographed and fitted by the
/// same instrument. run.bed = frozen or plane. Writes the case under liggghts/rep<k>/.
class PilingLiggghts final : public rigs::Rig {
 public:
  explicit PilingLiggghts(LaunchOptions options) : mOptions(std::move(options)) {}
  rigs::ParamSchema schema() const override;
  std::expected<rigs::RigResult, std::string> run(rigs::RunContext& ctx) override;

 private:
  LaunchOptions mOptions;
};

/// The LIGGGHTS version of a registered rig, or an error naming the rigs that have one.
std::expected<std::unique_ptr<rigs::Rig>, std::string> makeLiggghtsRig(const std::string& rig, const LaunchOptions& o);

}  // namespace dem::liggghts
