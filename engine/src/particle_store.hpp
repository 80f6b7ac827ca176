#pragma once
/// Struct-of-arrays particle storage (style.md 3): element spheres and rigid bodies.
/// Spheres of one body are contiguous. Lone spheres are bodies with one centred element.
#include <cstdint>
#include <vector>

#include "dem/types.hpp"
#include "models/hertz_batch.hpp"

namespace dem {

/// Element spheres (hot per-contact data).
struct SphereStore {
  std::vector<Vec3> position;     ///< world centre (unit: m)
  std::vector<models::SphereMotion> motion;  ///< velocity, omega of the body, |omega|, 1/|omega|
  std::vector<std::uint8_t> simple; ///< 1 = lone centred sphere (comOffset is zero)
  std::vector<Vec3> comOffset;    ///< centre - body centre of mass, world frame (unit: m)
  std::vector<double> radius;     ///< (unit: m)
  std::vector<double> invMass;    ///< 1 / body mass, 0 for fixed bodies (unit: 1/kg)
  std::vector<double> inertia;    ///< smallest principal moment of the body, 0 if fixed (unit: kg m^2)
  std::vector<BodyIndex> body;
  std::vector<MaterialId> material;
  std::vector<Vec3> localOffset;  ///< centre in the body's principal frame (unit: m)
  /// Contact force and torque (about the sphere centre) of this step's contact pass (unit: N,
  /// N m); scratch between the pass and the next when accumulateBodyForces swapped them into
  /// the body store (WorldImpl::swapForces): read BodyStore::force instead.
  std::vector<Vec3> force;
  std::vector<Vec3> torque;
  std::size_t size() const { return radius.size(); }
  /// f(column) for every column, in declaration order (the checkpoint's order; World::sortBodies).
  template <class F> void forEachColumn(F&& f) { eachColumn(*this, f); }
  template <class F> void forEachColumn(F&& f) const { eachColumn(*this, f); }

 private:
  template <class Self, class F> static void eachColumn(Self& s, F& f) {
    f(s.position), f(s.motion), f(s.simple), f(s.comOffset), f(s.radius), f(s.invMass), f(s.inertia), f(s.body), f(s.material),
        f(s.localOffset), f(s.force), f(s.torque);
  }
};

/// Rigid bodies.
struct BodyStore {
  std::vector<Vec3> position;         ///< centre of mass (unit: m)
  std::vector<Vec3> velocity;         ///< (unit: m/s)
  std::vector<Quat> orientation;      ///< principal frame -> world
  std::vector<Vec3> angularMomentum;  ///< about the centre of mass, world frame (unit: kg m^2/s)
  std::vector<Vec3> angularVelocity;  ///< world frame (unit: rad/s)
  std::vector<Vec3> force;            ///< contact force, this step (unit: N)
  std::vector<Vec3> torque;           ///< contact torque about the centre of mass (unit: N m)
  std::vector<double> mass;           ///< (unit: kg)
  std::vector<Vec3> inertia;          ///< principal moments (unit: kg m^2)
  std::vector<std::uint8_t> fixed;    ///< 1 = frozen
  std::vector<std::uint8_t> simple;   ///< 1 = one centred sphere, isotropic inertia
  std::vector<std::int32_t> firstSphere;
  std::vector<std::int32_t> sphereCount;
  std::size_t size() const { return mass.size(); }
  /// f(column) for every column, in declaration order (the checkpoint's order; World::sortBodies).
  template <class F> void forEachColumn(F&& f) { eachColumn(*this, f); }
  template <class F> void forEachColumn(F&& f) const { eachColumn(*this, f); }

 private:
  template <class Self, class F> static void eachColumn(Self& b, F& f) {
    f(b.position), f(b.velocity), f(b.orientation), f(b.angularMomentum), f(b.angularVelocity), f(b.force), f(b.torque), f(b.mass),
        f(b.inertia), f(b.fixed), f(b.simple), f(b.firstSphere), f(b.sphereCount);
  }
};

}  // namespace dem
