// Union mass properties (physics.md 5.1) against closed forms: one sphere, the two-sphere lens,
// symmetry, convergence with the grid, and the principal-frame transform.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "dem/clump_template.hpp"

namespace {

constexpr double cPi = std::numbers::pi;

/// Exact volume of the intersection lens of spheres R, r at centre distance d (|R-r| < d < R+r).
double lensVolume(double R, double r, double d) {
  return cPi * (R + r - d) * (R + r - d) * (d * d + 2 * d * r - 3 * r * r + 2 * d * R + 6 * r * R - 3 * R * R) /
         (12 * d);
}

/// Exact int over the part of a ball (radius R, at the origin) with z in [z0, z1] of:
/// 1 (volume) and rho^2 (moment about the z axis, unit density).
double sliceVolume(double R, double z0, double z1) {
  auto F = [&](double z) { return cPi * (R * R * z - z * z * z / 3.0); };
  return F(z1) - F(z0);
}
double sliceAxialMoment(double R, double z0, double z1) {
  // int pi/2 (R^2 - z^2)^2 dz
  auto F = [&](double z) {
    return 0.5 * cPi * (R * R * R * R * z - 2.0 * R * R * z * z * z / 3.0 + z * z * z * z * z / 5.0);
  };
  return F(z1) - F(z0);
}

struct TwoSphereExact {
  double volume;
  double axialInertia;  // about the line of centres, unit density
};

/// Union of balls R at (0,0,0) and r at (0,0,d): volume and axial moment by caps.
TwoSphereExact twoSphereUnion(double R, double r, double d) {
  const double x1 = (d * d + R * R - r * r) / (2 * d);  // plane of the intersection circle
  const double capR = sliceVolume(R, x1, R);             // part of ball R beyond the plane
  const double capr = sliceVolume(r, d - x1, r);         // part of ball r beyond the plane
  const double lens = capR + capr;
  const double vol = 4.0 / 3.0 * cPi * (R * R * R + r * r * r) - lens;
  const double iR = 8.0 / 15.0 * cPi * std::pow(R, 5);
  const double ir = 8.0 / 15.0 * cPi * std::pow(r, 5);
  const double iLens = sliceAxialMoment(R, x1, R) + sliceAxialMoment(r, d - x1, r);
  return {vol, iR + ir - iLens};
}

dem::ClumpTemplate twoSpheres(double R, double r, double d) {
  dem::ClumpTemplate t;
  t.name = "pair";
  t.centres = {dem::Vec3(0, 0, 0), dem::Vec3(0, 0, d)};
  t.radii = {R, r};
  return t;
}

}  // namespace

TEST_CASE("mass properties: single sphere is the closed form", "[engine][model]") {
  dem::ClumpTemplate t;
  t.centres = {dem::Vec3(1e-3, -2e-3, 3e-3)};
  t.radii = {1.5e-3};
  const double rho = 1370.0;
  const auto mp = dem::computeMassProperties(t, rho);
  const double v = 4.0 / 3.0 * cPi * std::pow(1.5e-3, 3);
  CHECK(mp.volume == Approx(v).epsilon(1e-12));
  CHECK(mp.mass == Approx(rho * v).epsilon(1e-12));
  CHECK((mp.centreOfMass - t.centres[0]).norm() < 1e-15);
  const double i = 0.4 * rho * v * 1.5e-3 * 1.5e-3;
  for (int k = 0; k < 3; ++k) CHECK(mp.principalMoments[k] == Approx(i).epsilon(1e-12));
  CHECK(std::abs(mp.inertia(0, 1)) < 1e-20);
}

TEST_CASE("mass properties: two overlapping spheres match the exact lens", "[engine][model]") {
  const double rho = 1000.0;
  struct Case { double R, r, d; };
  for (const Case c : {Case{1e-3, 1e-3, 1e-3}, Case{1.2e-3, 0.8e-3, 1.5e-3}, Case{1e-3, 0.6e-3, 0.7e-3}}) {
    // The lens formula and the cap integrals are independent closed forms; check they agree.
    const double lens = lensVolume(c.R, c.r, c.d);
    const double vol = 4.0 / 3.0 * cPi * (std::pow(c.R, 3) + std::pow(c.r, 3)) - lens;
    const TwoSphereExact ex = twoSphereUnion(c.R, c.r, c.d);
    REQUIRE(vol == Approx(ex.volume).epsilon(1e-12));

    const auto mp = dem::computeMassProperties(twoSpheres(c.R, c.r, c.d), rho, 40);
    CHECK(mp.volume == Approx(vol).epsilon(2e-4));
    CHECK(mp.mass == Approx(rho * vol).epsilon(2e-4));
    // Axial inertia: about the z axis (through both centres, so the COM shift does not matter).
    CHECK(mp.inertia(2, 2) == Approx(rho * ex.axialInertia).epsilon(5e-4));
    // The smallest principal moment is the axial one and its axis is the z axis.
    CHECK(mp.principalMoments[0] == Approx(rho * ex.axialInertia).epsilon(5e-4));
    CHECK(std::abs(mp.principalAxes.col(0).z()) == Approx(1.0).epsilon(1e-9));
    CHECK(std::abs(mp.centreOfMass.x()) < 1e-12);
    CHECK(std::abs(mp.centreOfMass.y()) < 1e-12);
  }
}

TEST_CASE("mass properties: converge to the exact lens as the grid is refined", "[engine][model]") {
  const double R = 1e-3, r = 0.7e-3, d = 1.1e-3;
  const TwoSphereExact ex = twoSphereUnion(R, r, d);
  // The grid error of the midpoint rule across the silhouette of a sphere goes like
  // (h/R)^1.5; the remainder after extrapolation is not of one sign, so check an envelope
  // that shrinks like cells^-1.5 rather than strict monotonicity.
  double volErr10 = 0.0, volErr80 = 0.0, inErr10 = 0.0, inErr80 = 0.0;
  for (int cells : {5, 10, 20, 40, 80}) {
    const auto mp = dem::computeMassProperties(twoSpheres(R, r, d), 1.0, cells);
    const double volErr = std::abs(mp.volume / ex.volume - 1.0);
    const double inErr = std::abs(mp.inertia(2, 2) / ex.axialInertia - 1.0);
    INFO("cells " << cells << " volume error " << volErr << " inertia error " << inErr);
    const double envelope = 0.2 * std::pow(cells, -1.5);
    CHECK(volErr < envelope);
    CHECK(inErr < envelope);
    if (cells == 10) { volErr10 = volErr; inErr10 = inErr; }
    if (cells == 80) { volErr80 = volErr; inErr80 = inErr; }
  }
  CHECK(volErr80 < 0.1 * volErr10);
  CHECK(inErr80 < 0.1 * inErr10);
  CHECK(volErr80 < 5e-5);
  CHECK(inErr80 < 5e-5);
}

TEST_CASE("mass properties: symmetric clumps give symmetric inertia", "[engine][model]") {
  // Three equal spheres on an equilateral triangle in the xy plane: the 3-fold axis makes the
  // in-plane tensor isotropic (Ixx = Iyy, Ixy = 0), and the COM is the triangle's centre.
  dem::ClumpTemplate t;
  const double a = 0.8e-3, r = 0.6e-3;
  const dem::Vec3 offset(0.3e-3, -0.2e-3, 0.1e-3);
  for (int k = 0; k < 3; ++k) {
    const double ang = 2.0 * cPi * k / 3.0 + 0.3;
    t.centres.push_back(offset + dem::Vec3(a * std::cos(ang), a * std::sin(ang), 0.0));
    t.radii.push_back(r);
  }
  const auto mp = dem::computeMassProperties(t, 1950.0, 40);
  CHECK((mp.centreOfMass - offset).norm() < 2e-4 * a);
  const double scale = mp.inertia.trace();
  CHECK(std::abs(mp.inertia(0, 0) - mp.inertia(1, 1)) < 1e-3 * scale);
  CHECK(std::abs(mp.inertia(0, 1)) < 1e-3 * scale);
  CHECK(std::abs(mp.inertia(0, 2)) < 1e-9 * scale);
  CHECK(std::abs(mp.inertia(1, 2)) < 1e-9 * scale);
  // The 3-fold (z) axis has the largest moment for a flat arrangement.
  CHECK(std::abs(mp.principalAxes.col(2).z()) == Approx(1.0).epsilon(1e-6));
  // Principal axes: orthonormal, right-handed, ascending moments, and they diagonalise I.
  CHECK((mp.principalAxes.transpose() * mp.principalAxes - dem::Mat3::Identity()).norm() < 1e-12);
  CHECK(mp.principalAxes.determinant() == Approx(1.0).epsilon(1e-12));
  CHECK(mp.principalMoments[0] <= mp.principalMoments[1]);
  CHECK(mp.principalMoments[1] <= mp.principalMoments[2]);
  const dem::Mat3 diag = mp.principalAxes.transpose() * mp.inertia * mp.principalAxes;
  for (int k = 0; k < 3; ++k) CHECK(diag(k, k) == Approx(mp.principalMoments[k]).epsilon(1e-9));
}

TEST_CASE("mass properties: principal frame puts the COM at the origin on diagonal inertia", "[engine][model]") {
  dem::ClumpTemplate t;
  t.centres = {dem::Vec3(0, 0, 0), dem::Vec3(1e-3, 0.5e-3, 0.2e-3), dem::Vec3(-0.4e-3, 0.9e-3, -0.6e-3)};
  t.radii = {0.7e-3, 0.5e-3, 0.6e-3};
  const auto mp = dem::computeMassProperties(t, 1300.0, 30);
  const dem::ClumpTemplate p = dem::toPrincipalFrame(t, mp);
  REQUIRE(p.size() == 3);
  // Sphere-to-sphere distances are preserved (rigid transform).
  CHECK((p.centres[1] - p.centres[0]).norm() == Approx((t.centres[1] - t.centres[0]).norm()).epsilon(1e-12));
  const auto mp2 = dem::computeMassProperties(p, 1300.0, 30);
  CHECK(mp2.volume == Approx(mp.volume).epsilon(2e-4));
  CHECK(mp2.centreOfMass.norm() < 1e-3 * 0.5e-3);
  const double scale = mp2.inertia.trace();
  CHECK(std::abs(mp2.inertia(0, 1)) < 1e-3 * scale);
  CHECK(std::abs(mp2.inertia(0, 2)) < 1e-3 * scale);
  CHECK(std::abs(mp2.inertia(1, 2)) < 1e-3 * scale);
  for (int k = 0; k < 3; ++k) CHECK(mp2.inertia(k, k) == Approx(mp.principalMoments[k]).epsilon(1e-3));
}
