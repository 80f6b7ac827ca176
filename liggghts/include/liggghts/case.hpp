#pragma once
/// Writing a LIGGGHTS 3.8 case from a rig definition (liggghts/README.md has the model mapping):
/// STL files of the walls, materials and the contact model, particle templates. Each helper
/// returns input-script text; the rig backends (liggghts/drop_tower.hpp) put them together.
#include <cstdint>
#include <expected>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/material.hpp"
#include "dem/types.hpp"
#include "liggghts/run.hpp"
#include "rigs/params.hpp"
#include "rigs/rig_common.hpp"

namespace dem::liggghts {

/// The version string result.json names.
inline constexpr const char* cEngineName = "liggghts 3.8";

/// One STL facet (counter-clockwise seen from the side its normal points to).
struct Triangle {
  Vec3 a, b, c;
};

/// The two triangles of a rectangle: centre, half sizes along two orthonormal in-plane axes u, v;
/// the facets face u x v.
std::vector<Triangle> quad(const Vec3& centre, const Vec3& u, const Vec3& v, double halfU, double halfV);
/// The 12 outward triangles of a box (centre, half extents, orientation).
std::vector<Triangle> box(const Vec3& centre, const Vec3& halfExtents, const Mat3& orientation = Mat3::Identity());
/// Writes an ASCII STL file.
std::expected<void, std::string> writeStl(const std::filesystem::path& path, const std::string& solidName,
                                          const std::vector<Triangle>& triangles);

/// The name of every case's input script in its case folder.
inline constexpr const char* cScriptName = "in.seedlab";
/// Writes the input script `text` as caseDir / cScriptName.
std::expected<void, std::string> writeScript(const std::filesystem::path& caseDir, const std::string& text);

/// A LIGGGHTS atom type: a material of ours.
struct AtomType {
  std::string name;  ///< our material name ("soybean", "soil")
  Material material;
};

/// One material pair with its interaction (types are 1-based indices into the type list).
struct TypePair {
  int a = 1, b = 1;
  InteractionParams params;
  bool inContact = true;  ///< false: the pair never touches in this case (e.g. two frozen bed spheres)
};

/// How our contact models were expressed (pair_style and every choice that is not exact).
struct ModelMapping {
  std::string pairStyle;               ///< "gran model hertz tangential history rolling_friction cdt ..."
  std::string wallModel;               ///< the same for fix wall/gran
  bool approximate = false;            ///< true when --allow-approx mapped something non-exactly
  std::vector<std::string> notes;      ///< stated differences and equivalences
  std::vector<double> cohesionEnergyDensity;  ///< per type pair (row-major, n x n), only with sjkr (unit: J/m^3)
  nlohmann::json toJson() const;
};

/// Maps the run's engine.* settings and the pairs' interactions onto LIGGGHTS. Refused (an error
/// naming the setting): JKR cohesion (surface energy > 0 on a pair in contact) unless
/// allowApprox (then sjkr with the stated equivalence, approximate = true), bonds, our
/// multi-contact correction (engine.multi_contact != none), tensile clipping, air drag.
/// `characteristicRadius` (m) is the R* used by the JKR -> sjkr equivalence.
std::expected<ModelMapping, std::string> mapContactModel(const rigs::ParamSet& params, const std::vector<AtomType>& types,
                                                         const std::vector<TypePair>& pairs, bool allowApprox,
                                                         double characteristicRadius);

/// The property/global block (youngsModulus, poissonsRatio, coefficientRestitution, -Friction,
/// -RollingFriction [, coefficientRollingViscousDamping, cohesionEnergyDensity]) plus
/// pair_style / pair_coeff.
std::string materialBlock(const std::vector<AtomType>& types, const std::vector<TypePair>& pairs,
                          const ModelMapping& mapping);

/// A multi-sphere template for fix particletemplate/multisphere: element spheres relative to
/// the centre of mass in world axes, and the inertia tensor in the same axes.
struct MultisphereTemplate {
  std::vector<Vec3> centres;  ///< (unit: m)
  std::vector<double> radii;  ///< (unit: m)
  double mass = 0.0;          ///< (unit: kg)
  Mat3 inertia = Mat3::Zero();  ///< about the centre of mass (unit: kg m^2)
  double density = 0.0;       ///< (unit: kg/m^3)
};
/// "fix <id> all particletemplate/multisphere ..." with explicit mass and inertia (use_density).
/// `bodyType` is the template's multisphere body type (LIGGGHTS wants one per template).
std::string multisphereTemplateFix(const std::string& id, int atomType, const MultisphereTemplate& t,
                                   std::uint64_t seed, int bodyType = 1);

/// What a one-seed case (drop tower, ramp) needs: the seed, atom types 1 = seed and 2 = soil
/// (the soil-faced walls), the pairs (only seed-soil touches; the others are written with
/// inContact = false so that their JKR or bond values are not refused), the model mapping and the
/// time step (0.4 of the Rayleigh step unless engine.time_step_s is set).
struct OneSeedCase {
  rigs::SeedModel seed;
  Material seedMaterial, soilMaterial;
  std::vector<AtomType> types;
  std::vector<TypePair> pairs;
  ModelMapping mapping;
  double dt = 0.0;  ///< (unit: s)
};
/// Errors name the rig ("drop_tower --engine liggghts: ..."); run.bed other than plane is refused.
std::expected<OneSeedCase, std::string> prepareOneSeedCase(const rigs::ParamSet& params,
                                                           const std::filesystem::path& dataDir,
                                                           const std::string& rigName, bool allowApprox);

/// The opening lines of every case: granular atoms, fixed boundaries, no Newton's third law
/// across processes, velocities communicated to ghosts, SI units.
std::string scriptPreamble();

/// "fix gravity" along our engine's gravity (WorldSettings::gravity).
std::string gravityFix();

/// One seed at the centre of mass `com`: a single sphere (create_atoms with t.radii[0] and
/// t.density, integrated by nve/sphere) when `single`, else the multisphere template `t` inserted
/// once, in its template orientation, somewhere in the box of half sizes `regionHalf` about
/// `com` (volume_limit lowers LIGGGHTS's 1e-10 m^3 minimum region volume for a smaller box),
/// integrated by fix multisphere. `insertStep` is the step at which the seed exists (0 for the
/// sphere, 1 for the clump).
std::string oneSeedBlock(bool single, const Vec3& com, const MultisphereTemplate& t, const Vec3& regionHalf,
                         std::int64_t& insertStep);

/// The common part of result.json's "liggghts" entry: how LIGGGHTS was launched (np, mpi_args,
/// hostfile, allow_approx) and the model mapping (approximate, model); each rig adds its own keys.
nlohmann::json launchJson(const LaunchOptions& o, const ModelMapping& mapping);

/// One STL wall of a case: `fix <name> all mesh/surface file <name>.stl type <type>`.
struct MeshWall {
  std::string name;
  int type = 2;  ///< atom type of the wall's material
};
/// The mesh/surface fixes of `meshes`.
std::string meshSurfaces(const std::vector<MeshWall>& meshes);
/// "fix <id> <group> wall/gran <wall model> mesh n_meshes N meshes ..." over `meshes`.
std::string meshWallFix(const std::string& id, const std::string& group, const std::vector<MeshWall>& meshes,
                        const ModelMapping& mapping);

/// A prime above `from` (LIGGGHTS wants prime random seeds above 10000).
std::uint64_t primeAbove(std::uint64_t from);

/// Clump k of a case with one multisphere template per clump (body type k + 1): its template
/// tpl<k>, distribution dist<k>, a cube of half size `half` about its centre of mass `com`
/// (volume_limit lowered) and an insert/pack of that one body in the template's orientation.
/// Add "fix ms all multisphere" once after the last clump.
std::string oneClumpInsertion(std::size_t k, const MultisphereTemplate& t, const Vec3& com, double half);

/// Formats a double for an input script (round-trip precision).
std::string num(double v);

}  // namespace dem::liggghts
