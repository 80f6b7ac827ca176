#pragma once
// Shared set-ups for the engine tests.
#include <btBulletCollisionCommon.h>

#include <cmath>
#include <memory>

#include "dem/world.hpp"

namespace dem::test {

/// Material from Young's modulus E (Pa), Poisson nu and density rho (kg/m^3).
inline Material materialE(const std::string& name, double E, double nu, double rho) {
  Material m;
  m.name = name;
  m.density = rho;
  m.poisson = nu;
  m.shearModulus = E / (2.0 * (1.0 + nu));
  return m;
}

/// A practically rigid wall material (E* -> E_particle / (1 - nu^2)).
inline Material rigidMaterial() { return materialE("rigid", 1e25, 0.25, 1e4); }

/// Infinite plane through `point` with outward unit normal `n`, as a Bullet static plane.
inline WallDef planeWall(const Vec3& n, const Vec3& point, MaterialId m, const std::string& name = "plane") {
  WallDef d;
  const Vec3 nn = n.normalized();
  d.shape = std::make_shared<btStaticPlaneShape>(btVector3(nn.x(), nn.y(), nn.z()), nn.dot(point));
  d.material = m;
  d.name = name;
  return d;
}

/// Hertz closed form (physics.md 6): delta_max, F_max, t_c for approach speed v.
struct HertzImpact {
  double deltaMax, forceMax, contactTime;
};
inline HertzImpact hertzImpact(double mStar, double rStar, double eStar, double v) {
  HertzImpact h;
  h.deltaMax = std::pow(15.0 * mStar * v * v / (16.0 * eStar * std::sqrt(rStar)), 0.4);
  h.forceMax = 4.0 / 3.0 * eStar * std::sqrt(rStar) * std::pow(h.deltaMax, 1.5);
  h.contactTime = 2.868 * std::pow(mStar * mStar / (rStar * eStar * eStar * v), 0.2);
  return h;
}

inline double sphereMass(double rho, double r) { return rho * 4.0 / 3.0 * M_PI * r * r * r; }

}  // namespace dem::test
