// Contact sub-model kernels against closed forms (physics.md 1).
#include <catch2/catch.hpp>

#include <cmath>

#include "models/contact_law.hpp"

using namespace dem;
using namespace dem::models;

TEST_CASE("Hertz normal force and stiffness follow physics.md 1.2", "[model]") {
  const double eStar = 1e9, rStar = 2e-3, delta = 1e-5;
  const double sqrtRd = std::sqrt(rStar * delta);
  CHECK(HertzNormal::elasticForce(eStar, sqrtRd, delta) == Approx(4.0 / 3.0 * eStar * std::sqrt(rStar) * std::pow(delta, 1.5)));
  CHECK(HertzNormal::stiffness(eStar, sqrtRd) == Approx(2.0 * eStar * std::sqrt(rStar * delta)));
  // beta = ln e / sqrt(ln^2 e + pi^2); factor = -2 sqrt(5/6) beta.
  const double e = 0.5, le = std::log(e);
  CHECK(restitutionDampingFactor(e) == Approx(-2.0 * std::sqrt(5.0 / 6.0) * le / std::sqrt(le * le + M_PI * M_PI)));
  CHECK(restitutionDampingFactor(1.0) == 0.0);
}

namespace {

struct TangentialCase {
  PairParams p;
  ContactInput in;
  ContactOutput out;
  ContactHistory h;
};

TangentialCase makeCase(Coulomb variant) {
  TangentialCase c;
  c.p.eStar = 1e8;
  c.p.gStar = 4e7;
  c.p.mu = 0.3;
  c.p.dampFactor = restitutionDampingFactor(0.5);
  c.p.tangentialDampRatio = std::sqrt(4.0 * c.p.gStar / c.p.eStar);
  c.p.coulomb = variant;
  c.in.n = Vec3::UnitZ();
  c.in.delta = 1e-5;
  c.in.rStar = 1e-3;
  c.in.mStar = 1e-3;
  c.in.dt = 1e-6;
  return c;
}

}  // namespace

TEST_CASE("Coulomb variant A limits |F_t| to mu |F_n^el| and resets the spring", "[model]") {
  TangentialCase c = makeCase(Coulomb::ElasticOnly);
  HertzNormal::apply(c.p, c.in, -0.5, c.out);  // approaching: damping adds to F_n
  REQUIRE(c.out.fn > c.out.fnElastic);
  c.h.xi = Vec3(1e-3, 0, 0);  // far beyond the limit
  MindlinTangential::apply(c.p, c.in, Vec3(0.1, 0, 0), c.h, c.out);
  CHECK(c.out.ft.norm() == Approx(c.p.mu * c.out.fnElastic));
  CHECK(c.out.ft.x() < 0.0);
  CHECK((c.out.st * c.h.xi).norm() == Approx(c.p.mu * c.out.fnElastic));
}

TEST_CASE("Coulomb variant B limits |F_t| to mu |F_n| including damping", "[model]") {
  TangentialCase c = makeCase(Coulomb::TotalNormal);
  HertzNormal::apply(c.p, c.in, -0.5, c.out);
  c.h.xi = Vec3(0, 1e-3, 0);
  MindlinTangential::apply(c.p, c.in, Vec3(0, 0.1, 0), c.h, c.out);
  CHECK(c.out.ft.norm() == Approx(c.p.mu * c.out.fn));
}

TEST_CASE("Coulomb variant C rescales the damped trial force to mu |F_n|", "[model]") {
  TangentialCase c = makeCase(Coulomb::IncludeDamping);
  HertzNormal::apply(c.p, c.in, -0.5, c.out);
  c.h.xi = Vec3(1e-3, 1e-3, 0);
  const Vec3 vt(0.1, 0.0, 0.0);
  MindlinTangential::apply(c.p, c.in, vt, c.h, c.out);
  CHECK(c.out.ft.norm() == Approx(c.p.mu * c.out.fn));
  // xi is backed out from the elastic part: F_t = -S_t xi - c_t v_t.
  const double ct = c.out.cn * c.p.tangentialDampRatio;
  CHECK((c.out.ft - (-c.out.st * c.h.xi - ct * vt)).norm() < 1e-9 * c.out.ft.norm());
}

TEST_CASE("Below the Coulomb limit the tangential force is the spring plus dashpot", "[model]") {
  TangentialCase c = makeCase(Coulomb::ElasticOnly);
  HertzNormal::apply(c.p, c.in, 0.0, c.out);
  const Vec3 vt(1e-3, 0, 0);
  MindlinTangential::apply(c.p, c.in, vt, c.h, c.out);
  const double st = 8.0 * c.p.gStar * std::sqrt(c.in.rStar * c.in.delta);
  CHECK(c.out.st == Approx(st));
  const double ct = c.p.dampFactor * std::sqrt(st * c.in.mStar);
  CHECK(c.out.ft.x() == Approx(-st * vt.x() * c.in.dt - ct * vt.x()));
}

TEST_CASE("Tangential spring rotation projects and keeps the length", "[model]") {
  Vec3 xi(1.0, 0.0, 1.0);
  MindlinTangential::rotateSpring(xi, Vec3::UnitZ(), true);
  CHECK(xi.z() == Approx(0.0).margin(1e-15));
  CHECK(xi.norm() == Approx(std::sqrt(2.0)));
  Vec3 xi2(1.0, 0.0, 1.0);
  MindlinTangential::rotateSpring(xi2, Vec3::UnitZ(), false);
  CHECK(xi2.norm() == Approx(1.0));
}

TEST_CASE("Type A rolling torque opposes the body's own spin with mu_r F_n R", "[model]") {
  const Vec3 w(0.0, 3.0, 4.0);
  const Vec3 t = CdtRolling::torque(0.1, 2.0, 0.01, w, -1.0, 0.0, 1e-6, false);
  CHECK(t.norm() == Approx(0.1 * 2.0 * 0.01));
  CHECK(t.dot(w) < 0.0);
  CHECK((t.normalized() + w.normalized()).norm() < 1e-12);
  // The anti-chatter cap: |tau| dt <= I |omega|.
  const Vec3 tc = CdtRolling::torque(0.1, 2.0, 0.01, w, -1.0, 1e-12, 1e-6, true);
  CHECK(tc.norm() == Approx(1e-12 * 5.0 / 1e-6));
}

TEST_CASE("Type C rolling spring saturates at mu_r R F_n", "[model]") {
  PairParams p;
  p.muR = 0.05;
  p.etaR = 0.3;
  ContactInput in;
  in.n = Vec3::UnitZ();
  in.delta = 1e-5;
  in.rStar = 2e-3;
  in.dt = 1e-5;
  in.omegaI = Vec3(100.0, 0, 0);
  in.omegaJ = Vec3::Zero();
  in.rollInertia = 1e-9;
  ContactOutput out;
  out.fnElastic = 1.0;
  out.fn = 1.0;
  ContactHistory h;
  for (int k = 0; k < 1000; ++k) EpsdRolling::apply(p, in, h, out);
  CHECK(out.torqueI.norm() == Approx(p.muR * in.rStar * out.fn));
  CHECK(out.torqueI.x() < 0.0);
  CHECK((out.torqueJ + out.torqueI).norm() < 1e-15);
}
