#pragma once
/// World settings: every engine-wide choice of physics.md, with in-class SI defaults
/// (EDEM-compatible where physics.md offers a choice).
#include <vector>

#include "dem/types.hpp"

namespace dem {

/// Coulomb limit of the tangential spring (physics.md 1.3).
enum class CoulombVariant {
  ElasticOnly,      ///< A (EDEM API example, default): |S_t xi| vs mu_s |F_n^el|, no damping when sliding
  TotalNormal,      ///< B (LIGGGHTS): as A but with mu_s |F_n| (F_n including damping)
  IncludeDamping    ///< C (LAMMPS/DEM-Engine): damping in the trial force, total rescaled
};

/// Multiple-contact-point correction for multi-sphere bodies (physics.md 4).
enum class MultiContact {
  None,             ///< EDEM / LIGGGHTS: every element pair is an independent contact (default)
  Average,          ///< option 1: forces of each sub-contact scaled by w_k = 1/N_IJ
  OverlapWeighted,  ///< option 1: w_k = delta_k / sum_m delta_m
  DampingMass,      ///< option 2: m*/N_IJ in the damping coefficients only
  Merge             ///< option 3: one merged contact per body pair and normal cluster
};

/// EDEM JKR cohesion version (physics.md 2.4).
enum class JkrVersion {
  V1,  ///< "Hertz-Mindlin with JKR Cohesion": one F(delta) curve on loading and unloading (default)
  V2   ///< "JKR Version 2": no force until touch, detach at delta_c and forget
};

/// Translational integrator (physics.md 5.2).
enum class Integrator {
  VelocityVerlet    ///< default
};

/// Engine-wide settings (SI units).
struct WorldSettings {
  Vec3 gravity{0.0, 0.0, -9.81};     ///< (unit: m/s^2)
  double timeStep = 1e-6;            ///< (unit: s)
  double skin = 0.0;                 ///< neighbour skin (unit: m); 0 = automatic (0.4 * min radius)
  int threads = 1;                   ///< OpenMP threads (>= 1); results are bit-identical for any count
  /// The threads' first shares of the contact pass's modelled work (one per thread, each > 0;
  /// empty = equal). The engine corrects them from the time each thread is busy; only the speed
  /// depends on them, never the bits (tests, tuning).
  std::vector<double> threadShares{};
  CoulombVariant coulomb = CoulombVariant::ElasticOnly;  ///< physics.md 1.3
  MultiContact multiContact = MultiContact::None;        ///< physics.md 4
  bool tensileClipping = false;      ///< clip F_n >= 0 (physics.md 1.2; EDEM default off)
  bool rescaleTangential = true;     ///< rescale xi to its old length after projection (physics.md 1.3 step 1)
  double maxStableFraction = 0.4;    ///< refuse dt > fraction * Rayleigh step (physics.md 5.3)
  bool rollingTorqueCap = true;      ///< cap |tau_r| dt <= |I omega| for type A (anti-chatter, physics.md 1.4 "ours")
  double mergeAngle = 20.0;          ///< theta_merge of MultiContact::Merge and of mesh patches (unit: degree)
  bool recordContacts = false;       ///< fill World::contacts() after every step (costs a pass over contacts)
  bool bondRawVectors = false;       ///< bonds keep raw global vectors like the EDEM example (physics.md 3 `edem_raw_vectors`)
  JkrVersion jkrVersion = JkrVersion::V1;  ///< physics.md 2.4
  double runawaySpeed = 1e3;         ///< StepError if a body moves faster than this (unit: m/s)
  bool airDrag = false;              ///< quadratic air drag F = -1/2 rho Cd A |v| v on every moving body (air_drag.cpp)
  double airDensity = 1.204;         ///< air density rho (unit: kg/m^3; 20 C, 1 atm)
  double airDragCd = 0.47;           ///< drag coefficient Cd (dimensionless; 0.47 = a sphere at Re 1e3-1e5)
  /// Beds of at least this many spheres prefetch the partner sphere's data in the pair loop and
  /// write the spheres' motion records past the cache in the integration (their columns outgrow
  /// the last-level cache; README, Speed). A tuning knob only: the results are the same bits
  /// either way. 0 = always.
  std::int64_t prefetchSpheres = 32768;
};

}  // namespace dem
