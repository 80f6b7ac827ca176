// The clump lanes of integrateFirstHalf() against the scalar functions they vectorise: kick,
// drift, richardsonUpdate() and angularVelocityFromMomentum() body by body, and the element
// spheres placed with the rotation matrix of the new orientation. The lanes write Eigen's
// arithmetic out in Eigen's order, so the comparison is to the bit, not to a tolerance.
#include <catch2/catch.hpp>

#include <cstring>
#include <vector>

#include "dem/verification_scenarios.hpp"
#include "src/integrate.hpp"

namespace {

using namespace dem;

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(const Vec3& a, const Vec3& b) { return sameBits(a.x(), b.x()) && sameBits(a.y(), b.y()) && sameBits(a.z(), b.z()); }

/// n bodies: clumps of 2-4 and 17 element spheres with three distinct moments, lone spheres between
/// them, some frozen bodies; random state, forces and torques.
void randomBodies(BodyStore& b, SphereStore& s, int n, std::uint64_t seed) {
  verify::Lcg u{seed};
  auto r = [&](double scale) { return scale * (2.0 * u() - 1.0); };
  for (int k = 0; k < n; ++k) {
    const bool lone = k % 5 == 1, frozen = k % 13 == 7;
    const int spheres = lone ? 1 : (k % 7 == 0 ? 17 : 2 + k % 3);  // some as large as a kidney bean
    b.position.push_back(Vec3(r(0.1), r(0.1), r(0.1)));
    b.velocity.push_back(Vec3(r(1.0), r(1.0), r(1.0)));
    Quat q(r(1.0), r(1.0), r(1.0), r(1.0));
    q.normalize();
    b.orientation.push_back(lone ? Quat(Quat::Identity()) : q);
    const double m = 1e-4 * (1.0 + u());
    const Vec3 inertia = lone ? Vec3::Constant(4e-10) : Vec3(2e-10 * (1.0 + u()), 3e-10 * (1.0 + u()), 5e-10 * (1.0 + u()));
    b.angularMomentum.push_back(Vec3(r(1e-8), r(1e-8), r(1e-8)));
    b.angularVelocity.push_back(Vec3::Zero());
    b.force.push_back(Vec3(r(1e-2), r(1e-2), r(1e-2)));
    b.torque.push_back(Vec3(r(1e-5), r(1e-5), r(1e-5)));
    b.mass.push_back(m);
    b.inertia.push_back(inertia);
    b.fixed.push_back(frozen ? 1 : 0);
    b.simple.push_back(lone ? 1 : 0);
    b.firstSphere.push_back(static_cast<std::int32_t>(s.size()));
    b.sphereCount.push_back(spheres);
    for (int e = 0; e < spheres; ++e) {
      const Vec3 local = lone ? Vec3(Vec3::Zero()) : Vec3(r(2e-3), r(2e-3), r(2e-3));
      s.position.push_back(b.position.back());
      s.motion.push_back({});
      s.simple.push_back(lone ? 1 : 0);
      s.comOffset.push_back(Vec3::Zero());
      s.radius.push_back(1e-3);
      s.invMass.push_back(frozen ? 0.0 : 1.0 / m);
      s.inertia.push_back(frozen ? 0.0 : inertia.minCoeff());
      s.body.push_back(static_cast<BodyIndex>(k));
      s.material.push_back(0);
      s.localOffset.push_back(local);
      s.force.push_back(Vec3::Zero());
      s.torque.push_back(Vec3::Zero());
    }
  }
}

}  // namespace

TEST_CASE("clump lanes of the first half give the bits of the scalar kick, Richardson update and omega", "[engine][integrate]") {
  const Vec3 g(0.0, 0.0, -9.81);
  const double dt = 5e-6, h = 0.5 * dt;
  for (const bool pending : {false, true})
    for (const int threads : {1, 2}) {
      INFO("pending kick " << pending << ", " << threads << " thread(s)");
      BodyStore b;
      SphereStore s;
      randomBodies(b, s, 9000, 99);  // several chunks of 256 bodies, a partial lane batch at the end
      const BodyStore before = b;
      REQUIRE(integrateFirstHalf(b, s, g, dt, threads, pending, 1e3));
      int clumps = 0, mismatched = 0;
      for (std::size_t k = 0; k < b.size(); ++k) {
        if (before.fixed[k] || before.simple[k]) continue;
        ++clumps;
        Vec3 v = before.velocity[k], l = before.angularMomentum[k];
        for (int kick = 0; kick < (pending ? 2 : 1); ++kick) {
          v += h * (before.force[k] / before.mass[k] + g);
          l += h * before.torque[k];
        }
        const Vec3 x = before.position[k] + dt * v;
        const Quat q = richardsonUpdate(before.orientation[k], before.inertia[k], l, dt);
        const Vec3 w = angularVelocityFromMomentum(q, before.inertia[k], l);
        bool same = sameBits(b.velocity[k], v) && sameBits(b.angularMomentum[k], l) && sameBits(b.position[k], x) &&
                    sameBits(b.angularVelocity[k], w);
        for (int c = 0; c < 4; ++c) same = same && sameBits(b.orientation[k].coeffs()[c], q.coeffs()[c]);
        const Mat3 R = q.toRotationMatrix();
        for (auto e = static_cast<std::size_t>(b.firstSphere[k]); e < static_cast<std::size_t>(b.firstSphere[k] + b.sphereCount[k]); ++e) {
          const Vec3 off = R * s.localOffset[e];
          same = same && sameBits(s.position[e], Vec3(x + off)) && sameBits(s.motion[e].velocity, Vec3(v + w.cross(off))) &&
                 sameBits(s.motion[e].omega, w) && sameBits(s.comOffset[e], off) && sameBits(s.motion[e].omegaMag, w.norm()) &&
                 sameBits(s.motion[e].omegaInv, 1.0 / w.norm());
        }
        mismatched += same ? 0 : 1;
      }
      CHECK(clumps > 6000);
      CHECK(mismatched == 0);
    }
}

TEST_CASE("clump lanes of the second half give the bits of the scalar kick and omega", "[engine][integrate]") {
  const Vec3 g(0.0, 0.0, -9.81);
  const double dt = 5e-6, h = 0.5 * dt;
  for (const int threads : {1, 2}) {
    INFO(threads << " thread(s)");
    BodyStore b;
    SphereStore s;
    randomBodies(b, s, 9000, 7);
    const BodyStore before = b;
    REQUIRE(integrateSecondHalf(b, s, g, dt, threads, 1e3));
    int clumps = 0, mismatched = 0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      if (before.fixed[k] || before.simple[k]) continue;
      ++clumps;
      const Vec3 v = before.velocity[k] + h * (before.force[k] / before.mass[k] + g);
      const Vec3 l = before.angularMomentum[k] + h * before.torque[k];
      const Vec3 w = angularVelocityFromMomentum(before.orientation[k], before.inertia[k], l);
      const bool same = sameBits(b.velocity[k], v) && sameBits(b.angularMomentum[k], l) && sameBits(b.angularVelocity[k], w) &&
                        sameBits(b.position[k], before.position[k]);
      mismatched += same ? 0 : 1;
    }
    CHECK(clumps > 6000);
    CHECK(mismatched == 0);
  }
}

TEST_CASE("a clump whose kick leaves it too fast fails the step's check in its lane", "[engine][integrate]") {
  BodyStore b;
  SphereStore s;
  randomBodies(b, s, 200, 3);
  std::size_t k = 0;
  while (b.simple[k] || b.fixed[k]) ++k;
  b.velocity[k] = Vec3(50.0, 0.0, 0.0);  // above the 10 m/s limit below; every other body is slower
  CHECK_FALSE(integrateSecondHalf(b, s, Vec3::Zero(), 5e-6, 1, 10.0));
  b.position[k] = Vec3(std::nan(""), 0.0, 0.0);
  b.velocity[k] = Vec3::Zero();
  CHECK_FALSE(integrateFirstHalf(b, s, Vec3::Zero(), 5e-6, 1, false, 10.0));
}
