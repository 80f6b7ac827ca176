#pragma once
/// Random sequential insertion of multi-sphere templates into a region without overlap, with
/// uniformly random orientations, to a target count, mass or bulk density. Needs no engine:
/// the result is a list of placements that a rig hands to dem::World (settle.hpp).
///
/// Algorithm: particles are drawn one after another from one std::mt19937_64 (template by
/// weight, then volume scale, then orientation, then trial positions), so a seed fixes the
/// result. A trial centre of mass is uniform in the region shrunk by the particle's smallest
/// element radius; it is accepted if every element sphere lies inside the region (with
/// `wallGap`) and clears every sphere already placed (and every obstacle) by `minGap`
/// (checked on a uniform cell grid of cell size >= the largest sphere diameter, so each test
/// looks at 27 cells). After `maxAttemptsPerParticle` rejected trials of one particle the
/// region is taken as full: the result says so (reached = false) and keeps what was placed.
#include <cstdint>
#include <expected>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "dem/clump_template.hpp"
#include "particles/distributions.hpp"

namespace dem::particles {

/// Axis-aligned box [lo, hi] (unit: m).
struct BoxRegion {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Ones();
};

/// Vertical (z-axis) cylinder: base circle centre, radius and height (unit: m).
struct CylinderRegion {
  Vec3 baseCentre = Vec3::Zero();
  double radius = 0.5;
  double height = 1.0;
};

/// A box of any orientation, e.g. the piling rig's charging box: the box [-halfExtents,
/// halfExtents] in its own frame, placed by `pose` (box frame -> world) (unit: m).
struct OrientedBoxRegion {
  Pose pose = Pose::Identity();
  Vec3 halfExtents = Vec3::Constant(0.5);
};

/// Where particles are inserted.
using Region = std::variant<BoxRegion, CylinderRegion, OrientedBoxRegion>;

/// Volume of a region (unit: m^3).
double regionVolume(const Region& r);
/// Whether a sphere (centre, radius, unit: m) lies inside the region with clearance `gap` (m).
bool sphereInside(const Region& r, const Vec3& centre, double radius, double gap = 0.0);

/// What to insert.
struct InsertionTarget {
  /// What `value` counts.
  enum class Kind {
    Count,       ///< number of particles
    Mass,        ///< total particle mass (kg)
    BulkDensity  ///< total mass / region volume (kg/m^3)
  };
  Kind kind = Kind::Count;  ///< what to reach
  double value = 0.0;  ///< count (dimensionless), mass (kg) or bulk density (kg/m^3 of region volume)
  /// Exactly n particles.
  static InsertionTarget count(std::size_t n) { return {Kind::Count, static_cast<double>(n)}; }
  /// A total mass (unit: kg).
  static InsertionTarget mass(double kg) { return {Kind::Mass, kg}; }
  /// A bulk density over the region volume (unit: kg/m^3).
  static InsertionTarget bulkDensity(double kgPerM3) { return {Kind::BulkDensity, kgPerM3}; }
};

/// One kind of particle that can be inserted: a template in its principal frame (centre of
/// mass at the origin, as toPrincipalFrame gives), its mass properties at its density, and its
/// relative frequency.
struct InsertionTemplate {
  ClumpTemplate clump;     ///< principal frame (unit: m)
  MassProperties mass;     ///< computeMassProperties(clump, density)
  double weight = 1.0;     ///< relative frequency (>= 0)
  int material = 0;        ///< caller's material tag, copied to placements
};

/// Makes an InsertionTemplate from any template: moves it to its principal frame and integrates
/// its mass properties at `density` (kg/m^3).
InsertionTemplate makeInsertionTemplate(const ClumpTemplate& t, double density, double weight = 1.0,
                                        int material = 0);

/// Settings of insertParticles.
struct InsertionOptions {
  std::uint64_t seed = 1;               ///< seed of the std::mt19937_64
  int maxAttemptsPerParticle = 2000;    ///< rejected trials of one particle before the region counts as full
  bool randomOrientation = true;        ///< uniform on SO(3) (Shoemake); false = template axes = world axes
  /// Volume scale V / V_template per particle (a truncated normal of the volume ratio, e.g. the
  /// paper's normal distribution of volume); none = every particle at its template's size.
  std::optional<TruncatedNormal> volumeScale;
  double wallGap = 0.0;                 ///< clearance between spheres and the region boundary (unit: m)
  double minGap = 0.0;                  ///< clearance between spheres (unit: m)
  std::size_t maxParticles = 10'000'000;///< hard cap for mass / density targets
};

/// A fixed obstacle sphere (e.g. a bed already in place) (unit: m).
struct ObstacleSphere {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};

/// One inserted particle.
struct Placement {
  int templateIndex = 0;     ///< index into the templates passed to insertParticles
  double scale = 1.0;        ///< length scale of the template (volume scale^(1/3))
  Pose pose = Pose::Identity();  ///< principal (template) frame -> world; translation = centre of mass (m)
  double mass = 0.0;         ///< (unit: kg)
  int material = 0;          ///< the template's material tag
};

/// Outcome of an insertion.
struct InsertionResult {
  std::vector<Placement> placements;
  double mass = 0.0;             ///< total mass (unit: kg)
  double solidVolume = 0.0;      ///< total particle volume (unit: m^3)
  bool reached = false;          ///< the target was met (within one particle for mass/density)
  std::string message;           ///< why not, when !reached
  std::uint64_t attempts = 0;    ///< trial positions tested in all
  /// World element spheres of all placements, in order (unit: m).
  std::vector<Vec3> sphereCentres;
  std::vector<double> sphereRadii;  ///< (unit: m), parallel to sphereCentres
  std::vector<int> sphereBody;   ///< placement index of each sphere
};

/// Inserts particles. Errors (bad arguments) name the setting and its allowed range; a region
/// that fills before the target is not an error (see InsertionResult::reached). For mass and
/// bulk-density targets insertion stops at the particle count whose total mass is closest to
/// the target.
std::expected<InsertionResult, std::string> insertParticles(std::span<const InsertionTemplate> templates,
                                                            const Region& region, const InsertionTarget& target,
                                                            const InsertionOptions& options = {},
                                                            std::span<const ObstacleSphere> obstacles = {});

/// World-frame element spheres of one placement.
void placementSpheres(const InsertionTemplate& t, const Placement& p, std::vector<Vec3>& centres,
                      std::vector<double>& radii);

}  // namespace dem::particles
