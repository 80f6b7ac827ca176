#pragma once
/// The piling box's settings, geometry, soil bed, seeds and heap instrument, apart from the engine
/// that moves the seeds: the piling.* / camera.* / fit.* settings with the preset's values filled
/// in, the materials (with the frictionless side-wall material of the quick preset), the frozen
/// soil bed (prepareFrozenBed, settled once per run), the insert plate, the seeds of a replicate
/// (templates, sizes, orientations and positions drawn from run.random_seed + replicate) and the
/// heap instrument (the front photograph of a set of spheres, profileFromImage and the truth
/// profileFromParticles, the annotated photograph, the CSV rows and result entries). PilingBox
/// feeds the instrument our engine's final state; the LIGGGHTS backend (liggghts/) the state read
/// back from LIGGGHTS's final dump, so both engines pile the same seeds on the same bed and are
/// read by the same instrument (rigs.md section 5).
#include <cstdint>
#include <expected>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/clump_template.hpp"
#include "dem/types.hpp"
#include "dem/world_view.hpp"
#include "media/image.hpp"
#include "particles/material_db.hpp"
#include "rigs/instruments.hpp"
#include "rigs/params.hpp"
#include "rigs/progress.hpp"
#include "rigs/rig.hpp"
#include "rigs/rig_common.hpp"

namespace dem::render {
class SceneRenderer;
}

namespace dem::rigs {

/// The preset-resolved geometry of a run. x along the box (the plate at x = chargeLength, seeds
/// flow towards +x), y across the box (the camera looks along +y), z up.
struct PilingGeometry {
  double length = 0.15, depth = 0.025, height = 0.15;  ///< soil box (unit: m)
  double chargeLength = 0.05, chargeHeight = 0.05;     ///< charging box (unit: m)
  double plateThickness = 0.004;                       ///< insert plate (unit: m)
  int bedLayers = 1;
  bool smoothSides = true;  ///< frictionless side walls (y = 0 and y = depth)
};

/// The piling.*, camera.* and fit.* settings with the preset's values filled in.
struct PilingSettings {
  std::string preset;
  bool paper = false;
  std::string bedKind;  ///< run.bed: frozen or plane
  int reps = 1;
  PilingGeometry g;
  double settleMaxS = 0.0;   ///< longest stage 2 (unit: s)
  double maxTimeS = 0.0;     ///< end of the run at the latest (unit: s)
  double volumeSd = 0.0;     ///< relative SD of the seeds' volume
  double restS = 0.0;        ///< rest before the lift (unit: s)
  double liftSpeed = 0.0;    ///< (unit: m/s)
  double stillSpeed = 0.0;   ///< the heap is still below this seed speed (unit: m/s)
  double pixel = 0.0;        ///< front camera pixel (unit: m)
  double lowF = 0.2, highF = 0.8;
  nlohmann::json presetValues = nlohmann::json::object();  ///< every value the preset chose
  /// Stage 2 ends below this speed of the fastest seed (or at settleMaxS).
  double settleSpeed() const;
  /// The stage checks run every this many simulated seconds (unit: s).
  static constexpr double cCheckEvery = 2e-3;
  /// The heap must stay still this long (unit: s).
  static constexpr double cStillHold = 0.05;
};
/// Errors: run.bed = live, a charging box too long or too high for the box, fit fractions.
std::expected<PilingSettings, std::string> pilingSettings(const ParamSet& p);

/// The seed model, the materials database (with "acrylic_smooth" = acrylic without friction when
/// the side walls are smooth) and the names our engine registers, in order (seed, soil, acrylic
/// [, acrylic_smooth]).
struct PilingMaterials {
  SeedModel seed;
  particles::MaterialDb db;
  std::vector<std::string> names;
  Material seedMat, soilMat;
  std::string sideMaterial;  ///< "acrylic_smooth" or "acrylic"
};
std::expected<PilingMaterials, std::string> pilingMaterials(const ParamSet& p, const std::filesystem::path& dataDir,
                                                            const PilingSettings& s);

/// Stage 1: the frozen soil bed (settled once per run on our engine, from run.random_seed) or
/// none for a plane bed, its highest point and the insert plate's bottom above it.
struct PilingBed {
  std::optional<SoilBed> bed;
  double top = 0.0;          ///< highest point of the bed: the photograph's floor line is a pixel above (unit: m)
  double plateBottom = 0.0;  ///< (unit: m)
  /// Top of the loose fill in the charging box (2.2 x the settled height above the plate bottom).
  double chargeTop(const PilingGeometry& g) const;
};
std::expected<PilingBed, std::string> pilingBed(const ParamSet& p, const PilingSettings& s, const PilingMaterials& m,
                                                int threads, Progress& progress);

/// The insert plate: a box of these half extents about `centre` (unit: m), from the plate bottom
/// to the box's top, 2 mm wider than the box on each side.
struct PilingPlate {
  Vec3 centre = Vec3::Zero(), half = Vec3::Zero();
};
PilingPlate pilingPlate(const PilingGeometry& g, double plateBottom);

/// A replicate's time step (unit: s): engine.time_step_s if set, else engine.time_step_fraction of
/// the seeds' Rayleigh step (the seeds are the only moving bodies), capped just below the engine's
/// stable limit over every sphere; `allRayleigh` is the smallest Rayleigh step of any sphere, the
/// frozen bed's included (World::rayleighStep).
double pilingTimeStep(const ParamSet& p, const WorldSettings& ws, double seedRayleigh, double allRayleigh);

/// Height of the front camera's view (unit: m).
double pilingViewHeight(const PilingGeometry& g, double plateBottom);

/// One seed of a replicate: its clump scaled to its drawn size, in the template's principal
/// frame, and the pose of that frame (translation = centre of mass).
struct PilingSeed {
  ClumpTemplate clump;
  Pose pose = Pose::Identity();
  int templateIndex = 0;
  double scale = 1.0;
};
struct PilingSeeds {
  std::vector<PilingSeed> seeds;
  double minRadius = 1e300;  ///< smallest element radius (unit: m)
  std::size_t spheres = 0;
};
/// Stage 2's seeds of replicate `rep`: generated loose in the charging box (2.2 x the settled
/// height), run.random_seed + rep. Errors when piling.seed_count seeds do not fit.
std::expected<PilingSeeds, std::string> pilingSeeds(const ParamSet& p, const PilingSettings& s,
                                                    const PilingMaterials& m, const PilingBed& bed, int rep);

/// Spheres to photograph, in drawing order: seed = 1 for a seed sphere, 0 for a soil sphere.
struct HeapSpheres {
  std::vector<Vec3> centres;
  std::vector<double> radii;
  std::vector<std::uint8_t> seed;
};

/// One replicate's reading: the photograph's profile, the truth and the annotated photograph.
struct PilingReading {
  HeapProfile image, particles;
  media::Image annotated;
};
/// The instrument: photographs `spheres` with the orthographic front camera (seeds in the key
/// colour, soil in its own, walls hidden, flat shading), extracts and fits the heap boundary
/// above the floor line (a pixel above the bed's top), fits the truth on the seed spheres and
/// draws both lines. `walls` are passed to the renderer (hidden; our engine passes its own).
/// Errors when no flank can be fitted.
std::expected<PilingReading, std::string> readPilingHeap(render::SceneRenderer& renderer, const PilingSettings& s,
                                                         const PilingBed& bed, const HeapSpheres& spheres,
                                                         std::size_t seedCount, const std::string& seedKind, int rep,
                                                         std::span<const WallView> walls = {});

/// The outputs of the replicates: heap_profile.csv, piling_replicates.csv, heap_photo_r<k>.png
/// and extra.replicates[] of result.json.
class PilingOutputs {
 public:
  /// Opens the CSV files in `outDir` and names them in result.files.
  PilingOutputs(const std::filesystem::path& outDir, RigResult& result);
  /// Records replicate `rep` (instrument and truth values, CSV rows, photograph, json entry
  /// plus the keys of `extraKeys`). Returns the replicate's record, which replay() records again
  /// (the resume folder keeps it, with the photograph, for a run that goes on after a stop).
  std::expected<nlohmann::json, std::string> record(int rep, const PilingReading& r, std::size_t seeds, double liftTime,
                                                    double endTime, bool still, std::uint64_t randomSeed,
                                                    const nlohmann::json& extraKeys = nlohmann::json::object());
  /// Records a replicate from the record that record() returned; its photograph (`photo`, a file
  /// name) must already be in the output folder. False if the record is not one.
  bool replay(const nlohmann::json& rec);

 private:
  std::filesystem::path mOut;
  RigResult& mResult;
  std::ofstream mProfile, mSummary;
};

/// result.json's extra entries that do not depend on the engine: preset values, geometry, bed,
/// materials, interactions, camera and fit.
void pilingResultExtras(RigResult& result, const PilingSettings& s, const PilingMaterials& m, const PilingBed& bed);

}  // namespace dem::rigs
