#pragma once
/// The set-ups of the engine verification cases (dem::verify, engine/src/verification.cpp), shared
/// with the engine tests (tests/engine) that check more of the same scenarios: each scenario is
/// written once. Internal to the engine's verification and tests; rigs build their own worlds.
/// A set-up that cannot go on (a StepError, a sphere that never separates) throws ScenarioError.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/world.hpp"

namespace dem::verify {

/// Thrown by a scenario when it cannot go on; the message says what happened.
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---- materials, walls, closed forms ----------------------------------------------------------

/// Material from Young's modulus E (Pa), Poisson nu and density rho (kg/m^3).
Material materialE(const std::string& name, double E, double nu, double rho);

/// A practically rigid wall material (E* -> E_particle / (1 - nu^2)).
Material rigidMaterial();

/// The seed-like test material: E = 1e8 Pa, nu = 0.3, rho = 1100 kg/m^3.
Material seedMaterial();

/// 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j (physics.md 1.1) (unit: Pa).
double eStarOf(const Material& a, const Material& b);

/// Mass of a sphere of density rho (kg/m^3) and radius r (m) (unit: kg).
double sphereMass(double rho, double r);

/// Infinite plane through `point` with outward unit normal `n` (a Bullet static plane).
WallDef planeWall(const Vec3& n, const Vec3& point, MaterialId m, const std::string& name = "plane");

/// The planes of the box [0, L]^3, normals pointing into it: the floor, the lid z = L if
/// `lid`, then x = 0, x = L, y = 0, y = L.
void addBoxWalls(World& w, MaterialId id, double L, bool lid);

/// A 64-bit linear congruential generator (Knuth's MMIX constants): uniform doubles in [0, 1),
/// the same sequence on every platform (std's distributions are not specified to the bit).
struct Lcg {
  std::uint64_t seed;
  double operator()() {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) * 0x1.0p-53;
  }
};

/// Interaction with restitution e, static friction mu and rolling friction muR (all other fields default).
InteractionParams interaction(double e, double mu, double muR = 0.0);

/// Hertz closed form of an elastic impact (physics.md 6).
struct HertzImpact {
  double deltaMax = 0.0;     ///< (unit: m)
  double forceMax = 0.0;     ///< (unit: N)
  double contactTime = 0.0;  ///< (unit: s)
};
/// Hertz impact of reduced mass mStar (kg) and radius rStar (m), modulus eStar (Pa), approach speed v (m/s).
HertzImpact hertzImpact(double mStar, double rStar, double eStar, double v);

/// Static Hertz overlap under a normal load N (N) (unit: m).
double hertzOverlap(double N, double eStar, double rStar);

// ---- JKR cohesion (jkr_*) -----------------------------------------------------------------------

/// Surface energy (unit: J/m^2) and sphere radius (unit: m) of the JKR scenarios.
inline constexpr double cJkrGamma = 0.05, cJkrR = 0.005;

/// The soft JKR material: E = 1e7 Pa, nu = 0.3, rho = 1100 kg/m^3.
Material jkrMaterial();

/// A JKR sphere (body 0, R = cJkrR, gamma = cJkrGamma, restitution e, mu = 0.5) at rest with its
/// centre at R - delta (m) over the plane z = 0 of the same material, gravity g, dt = 2e-6 s.
World jkrWorld(double delta, const Vec3& g, double e = 0.3, JkrVersion version = JkrVersion::V1);

// ---- clumps (clump_precession, clump_incline) -------------------------------------------------

/// An asymmetric three-sphere clump (no two principal moments equal).
ClumpTemplate asymmetricClump();

/// A torque-free world (no gravity, dt = 1e-5 s, seed material) holding asymmetricClump() as body 0
/// at the identity pose, spinning at omega0 (rad/s, world frame).
World spinningClump(const Vec3& omega0);

/// RK4 (n steps) of Euler's equations I dw/dt = (I w) x w in the body frame over t (s).
Vec3 eulerRk4(Vec3 w, const Vec3& I, double t, int n);

/// Downhill displacement (m) of a flat three-sphere clump (seed material, e = 0.3, friction mu) on
/// a plane tilted by thetaDeg (gravity tilted), dt = 2e-6 s, in `duration` s after 0.05 s of settling.
double clumpSlide(double thetaDeg, double mu, double duration);

// ---- rolling resistance (rolling_*) -------------------------------------------------------------

/// Time step of the rolling scenarios (unit: s).
inline constexpr double cRollingDt = 2e-6;
/// Radius of the rolling sphere (unit: m).
inline constexpr double cRollingR = 0.005;

/// A sphere (body 0, R = cRollingR, seed material) at rest at the static Hertz overlap on the plane
/// z = 0, gravity tilted by thetaDeg about y (downhill is +x), dt = cRollingDt; interaction `ip`.
World sphereOnIncline(double thetaDeg, const InteractionParams& ip);

/// What rollOnPlane measures.
struct RollingRun {
  double v0 = 0.0;            ///< downhill speed at the start of the measurement (unit: m/s)
  double v1 = 0.0;            ///< downhill speed at the end (unit: m/s)
  double t = 0.0;             ///< measured duration (unit: s)
  double displacement = 0.0;  ///< downhill displacement over the measurement (unit: m)
  int spinFlips = 0;          ///< spin reversals in the second half of the run
  double maxLateSpin = 0.0;   ///< max |omega_y| in the second half (unit: rad/s)
};

/// sphereOnIncline with e = 0.3, mu = 0.9, rolling friction muR of `model` (eta_r = 0.3), given a
/// rolling downhill speed v0 (m/s); 0.01 s to settle, then `duration` s measured.
RollingRun rollOnPlane(double thetaDeg, double v0, double muR, RollingModel model, double duration);

// ---- bonds (bond_*) -----------------------------------------------------------------------------

/// Radius of the bonded spheres and the gap between them (unit: m).
inline constexpr double cBondR = 0.002, cBondGap = 1e-4;

/// The bonded spheres' material: E = 1e8 Pa, nu = 0.25, rho = 2500 kg/m^3.
Material bondMaterial();

/// The bond: S_n = 1e10 Pa/m, S_t = 5e9 Pa/m, sigma_c = 2e5 Pa, tau_c = 1e5 Pa, lambda = 1, formed at once.
BondParams bondParams();

/// Two spheres (bodies 0 and 1) R = cBondR along x, cBondGap apart (bonded through the gap), no
/// gravity, dt = 1e-7 s, e = 0.5, mu = 0.5, given velocities -+v along x and spins -+w about x.
World bondedPair(double v, double w);

// ---- determinism and checkpoints ----------------------------------------------------------------

/// A small settling bed: 343 spheres and 20 two-sphere clumps in a box, gravity, friction, rolling,
/// dt = 1e-5 s, with `threads` OpenMP threads, contact recording and a multi-contact mode, over
/// the other fields of `base`.
World makeBed(int threads, bool record = false, MultiContact mode = MultiContact::None, const WorldSettings& base = {});

/// Position, velocity, angular velocity and orientation of every body, in body order.
std::vector<double> stateWords(const World& w);

/// Number of state words whose bits differ (all of them if the sizes differ).
double differingWords(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace dem::verify
