// Engine verification cases (dem::verify, issue #3). Every case builds its own World through the
// public API (engine/include/dem) at a published or analytic set-up and compares what it measures
// with an expectation computed here from the closed form, the conservation law or the published
// number (physics.md sections 1-6). Nothing here calls the engine's own model kernels for an
// expected value, so a wrong kernel cannot agree with itself. The set-ups that tests/engine
// shares are declared in dem/verification_scenarios.hpp and defined here outside the anonymous
// namespace.
#include "dem/verification.hpp"

#include <btBulletCollisionCommon.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "dem/verification_scenarios.hpp"
#include "dem/world.hpp"

namespace dem::verify {
namespace {

constexpr double cPi = std::numbers::pi;
constexpr double cG = 9.81;
constexpr double cNaN = std::numeric_limits<double>::quiet_NaN();

/// Thrown inside a case when it cannot go on (a StepError, a set-up that did not happen).
using CaseFailure = ScenarioError;

void ok(const std::expected<void, StepError>& r) {
  if (!r) throw CaseFailure("step failed: " + r.error().message);
}
void ok(const std::expected<void, std::string>& r) {
  if (!r) throw CaseFailure(r.error());
}

}  // namespace

// ---- set-up helpers (verification_scenarios.hpp) ---------------------------------------------

Material materialE(const std::string& name, double E, double nu, double rho) {
  Material m;
  m.name = name;
  m.density = rho;
  m.poisson = nu;
  m.shearModulus = E / (2.0 * (1.0 + nu));
  return m;
}

Material rigidMaterial() { return materialE("rigid", 1e25, 0.25, 1e4); }

Material seedMaterial() { return materialE("seed", 1e8, 0.3, 1100); }

double eStarOf(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngsModulus() + (1.0 - b.poisson * b.poisson) / b.youngsModulus());
}

double sphereMass(double rho, double r) { return rho * 4.0 / 3.0 * cPi * r * r * r; }

WallDef planeWall(const Vec3& n, const Vec3& point, MaterialId m, const std::string& name) {
  WallDef d;
  const Vec3 nn = n.normalized();
  d.shape = std::make_shared<btStaticPlaneShape>(btVector3(nn.x(), nn.y(), nn.z()), nn.dot(point));
  d.material = m;
  d.name = name;
  return d;
}

InteractionParams interaction(double e, double mu, double muR) {
  InteractionParams ip;
  ip.restitution = e;
  ip.staticFriction = mu;
  ip.rollingFriction = muR;
  return ip;
}

void addBoxWalls(World& w, MaterialId id, double L, bool lid) {
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id, "floor"));
  if (lid) w.addWall(planeWall(-Vec3::UnitZ(), Vec3(0, 0, L), id, "lid"));
  w.addWall(planeWall(Vec3::UnitX(), Vec3::Zero(), id, "x0"));
  w.addWall(planeWall(-Vec3::UnitX(), Vec3(L, 0, 0), id, "x1"));
  w.addWall(planeWall(Vec3::UnitY(), Vec3::Zero(), id, "y0"));
  w.addWall(planeWall(-Vec3::UnitY(), Vec3(0, L, 0), id, "y1"));
}

HertzImpact hertzImpact(double mStar, double rStar, double eStar, double v) {
  HertzImpact h;
  h.deltaMax = std::pow(15.0 * mStar * v * v / (16.0 * eStar * std::sqrt(rStar)), 0.4);
  h.forceMax = 4.0 / 3.0 * eStar * std::sqrt(rStar) * std::pow(h.deltaMax, 1.5);
  h.contactTime = 2.868 * std::pow(mStar * mStar / (rStar * eStar * eStar * v), 0.2);
  return h;
}

double hertzOverlap(double N, double eStar, double rStar) { return std::pow(3.0 * N / (4.0 * eStar * std::sqrt(rStar)), 2.0 / 3.0); }

namespace {

std::size_t at(BodyIndex b) { return static_cast<std::size_t>(b); }


// ---- rows ----------------------------------------------------------------------------------

/// The worst point of a sweep: the candidate with the largest relError / tolerance.
struct Worst {
  double expected = cNaN, obtained = cNaN, tolerance = 0.0, score = -1.0;
  std::string where;
  void consider(double exp, double obt, double tol, std::string at) {
    const double err = relativeError(obt, exp);
    const double s = std::isnan(err) ? std::numeric_limits<double>::infinity() : err / tol;
    if (s > score) {
      score = s;
      expected = exp;
      obtained = obt;
      tolerance = tol;
      where = std::move(at);
    }
  }
};

/// Collects the rows of one case (tolerances scaled by RunOptions::toleranceScale).
class Rows {
 public:
  Rows(std::string name, double toleranceScale) : mName(std::move(name)), mScale(toleranceScale) {}
  void add(const std::string& quantity, double expected, double obtained, double tolerance, const std::string& source,
           const std::string& unit, const std::string& detail = {}) {
    mRows.push_back(makeResult(mName, quantity, expected, obtained, tolerance * mScale, source, unit, detail));
  }
  void add(const std::string& quantity, const Worst& w, const std::string& source, const std::string& unit) {
    add(quantity, w.expected, w.obtained, w.tolerance, source, unit, w.where);
  }
  /// A failing row when a precondition of the set-up does not hold (e.g. no collisions happened).
  void require(bool condition, const std::string& what) {
    if (!condition) mRows.push_back(makeResult(mName, "precondition: " + what, 1.0, 0.0, 0.0, "set-up", "-", "not met"));
  }
  const std::string& name() const { return mName; }
  std::vector<CaseResult> take() { return std::move(mRows); }

 private:
  std::string mName;
  double mScale;
  std::vector<CaseResult> mRows;
};

// ---- head-on impacts (Chung & Ooi tests 1-3, restitution) ----------------------------------

struct Impact {
  double deltaMax = 0.0, forceMax = 0.0, contactTime = 0.0, restitution = 0.0;
};

/// Two identical spheres approaching head-on at +-v along x, no gravity, dt = t_c / 400.
Impact sphereSphereImpact(const Material& m, double R, double v, double e) {
  const double mass = sphereMass(m.density, R);
  const HertzImpact h = hertzImpact(0.5 * mass, 0.5 * R, eStarOf(m, m), 2.0 * v);
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = h.contactTime / 400.0;
  World w(s);
  const MaterialId id = w.addMaterial(m);
  w.setInteraction(id, id, interaction(e, 0.0));
  const double gap = 0.2 * h.deltaMax;
  const BodyIndex a = w.addSphere(Vec3(-R - gap, 0, 0), R, id, Vec3(v, 0, 0));
  const BodyIndex b = w.addSphere(Vec3(R + gap, 0, 0), R, id, Vec3(-v, 0, 0));
  Impact r;
  double tIn = -1.0, tOut = -1.0;
  for (int k = 0; k < 20000; ++k) {
    ok(w.step());
    const auto view = w.view();
    const double delta = 2.0 * R - (view.bodies.position[at(b)] - view.bodies.position[at(a)]).norm();
    if (delta > 0.0 && tIn < 0.0) tIn = w.time();
    if (delta > 0.0) {
      r.deltaMax = std::max(r.deltaMax, delta);
      r.forceMax = std::max(r.forceMax, w.bodyForce(a).norm());
    }
    if (tIn > 0.0 && delta <= 0.0 && tOut < 0.0) tOut = w.time();
    if (tOut > 0.0 && w.time() > tOut + 0.1 * h.contactTime) break;
  }
  if (tOut < 0.0) throw CaseFailure(fmt::format("{}: the spheres did not separate within 20000 steps", m.name));
  r.contactTime = tOut - tIn;
  const auto view = w.view();
  r.restitution = (view.bodies.velocity[at(b)].x() - view.bodies.velocity[at(a)].x()) / (2.0 * v);
  return r;
}

/// A sphere hitting the plane z = 0 (material wallMat) head-on at speed v, dt = t_c / 400.
Impact sphereWallImpact(const Material& m, double R, double v, double e, const Material& wallMat) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  World w(s);
  const MaterialId id = w.addMaterial(m);
  const MaterialId wm = w.addMaterial(wallMat);
  const HertzImpact h = hertzImpact(sphereMass(m.density, R), R, eStarOf(m, wallMat), v);
  ok(w.setTimeStep(h.contactTime / 400.0));
  w.setInteraction(id, wm, interaction(e, 0.0));
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), wm, "floor"));
  const double gap = 0.2 * h.deltaMax;
  const BodyIndex a = w.addSphere(Vec3(0, 0, R + gap), R, id, Vec3(0, 0, -v));
  Impact r;
  double tIn = -1.0, tOut = -1.0;
  for (int k = 0; k < 20000; ++k) {
    ok(w.step());
    const double delta = R - w.view().bodies.position[at(a)].z();
    if (delta > 0.0 && tIn < 0.0) tIn = w.time();
    if (delta > 0.0) {
      r.deltaMax = std::max(r.deltaMax, delta);
      r.forceMax = std::max(r.forceMax, w.wallLoad(0).force.norm());
    }
    if (tIn > 0.0 && delta <= 0.0 && tOut < 0.0) tOut = w.time();
    if (tOut > 0.0 && w.time() > tOut + 0.1 * h.contactTime) break;
  }
  if (tOut < 0.0) throw CaseFailure(fmt::format("{}: the sphere did not leave the wall within 20000 steps", m.name));
  r.contactTime = tOut - tIn;
  r.restitution = w.view().bodies.velocity[at(a)].z() / v;
  return r;
}

const Material cGlass = materialE("glass", 4.8e10, 0.20, 2800);
const Material cLimestone = materialE("limestone", 2.0e10, 0.25, 2500);
const Material cAlAlloy2 = materialE("Al alloy", 7.0e10, 0.30, 2699);  // test 2
const Material cMgAlloy = materialE("Mg alloy", 4.0e10, 0.35, 1800);
const Material cAlOxide = materialE("Al oxide", 3.8e11, 0.23, 4000);
const Material cCastIron = materialE("cast iron", 1.0e11, 0.25, 7000);
const Material cAlAlloy = materialE("Al alloy", 7.0e10, 0.33, 2700);  // tests 4, 6-8
const Material cSteel = materialE("steel", 2.08e11, 0.30, 7850);
const Material cPolyethylene = materialE("polyethylene", 1.0e9, 0.40, 1400);
const Material cNylon = materialE("nylon", 2.5e9, 0.40, 1000);
const Material cCopper = materialE("copper", 1.2e11, 0.35, 8900);
const Material cSeed = seedMaterial();

void caseChungOoi1(Rows& rows) {
  struct Published {
    const Material* m;
    double deltaMax, forceMax, tc;
  };
  for (const Published& p : {Published{&cGlass, 274.1e-6, 10.70e3, 40.3e-6}, Published{&cLimestone, 368.3e-6, 7.108e3, 54.2e-6}}) {
    const Impact r = sphereSphereImpact(*p.m, 0.010, 10.0, 1.0);
    const std::string src = "Chung & Ooi 2011 test 1";
    rows.add(fmt::format("delta_max ({})", p.m->name), p.deltaMax, r.deltaMax, 0.01, src, "m");
    rows.add(fmt::format("F_max ({})", p.m->name), p.forceMax, r.forceMax, 0.01, src, "N");
    rows.add(fmt::format("contact time ({})", p.m->name), p.tc, r.contactTime, 0.01, src, "s");
    rows.add(fmt::format("rebound e ({})", p.m->name), 1.0, r.restitution, 0.01, src + " (e = 1)", "-");
  }
}

void caseChungOoi2(Rows& rows) {
  struct Published {
    const Material* m;
    double deltaMax, forceMax, tc;
  };
  for (const Published& p : {Published{&cAlAlloy2, 49.72e-6, 11.37e3, 0.732e-3}, Published{&cMgAlloy, 52.12e-6, 7.233e3, 0.767e-3}}) {
    const Impact r = sphereWallImpact(*p.m, 0.10, 0.2, 1.0, rigidMaterial());
    const std::string src = "Chung & Ooi 2011 test 2";
    rows.add(fmt::format("delta_max ({})", p.m->name), p.deltaMax, r.deltaMax, 0.01, src, "m");
    rows.add(fmt::format("F_max ({})", p.m->name), p.forceMax, r.forceMax, 0.01, src, "N");
    rows.add(fmt::format("contact time ({})", p.m->name), p.tc, r.contactTime, 0.01, src, "s");
    rows.add(fmt::format("rebound e ({})", p.m->name), 1.0, r.restitution, 0.01, src + " (e = 1)", "-");
  }
}

constexpr double cRestitutions[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};

void caseChungOoi3(Rows& rows) {
  for (const Material* m : {&cAlOxide, &cCastIron}) {
    Worst w;
    for (double e : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}) {
      const Impact r = sphereWallImpact(*m, 2.5e-3, 3.9, e, rigidMaterial());
      w.consider(e, r.restitution, 0.01, fmt::format("worst at e_in = {:.1f}", e));
    }
    rows.add(fmt::format("e_out, worst of e_in 0.1-1 ({})", m->name), w, "Chung & Ooi 2011 test 3: e_out = e_in", "-");
  }
}

void caseRestitutionWall(Rows& rows) {
  // A seed-like sphere on a wall of the same (soft) material: both sides deform.
  const Material m = materialE("seed", 2.6e7, 0.3, 1100);
  Worst w;
  for (double e : cRestitutions) {
    const Impact r = sphereWallImpact(m, 3e-3, 1.0, e, m);
    w.consider(e, r.restitution, 0.01, fmt::format("worst at e_in = {:.1f}", e));
  }
  rows.add("e_out, worst of e_in 0.1-0.9", w, "input e (physics.md 1.2 damping)", "-");
}

void caseRestitutionSphere(Rows& rows) {
  Worst w;
  for (double e : cRestitutions) {
    const Impact r = sphereSphereImpact(cAlOxide, 2.5e-3, 1.95, e);
    w.consider(e, r.restitution, 0.01, fmt::format("worst at e_in = {:.1f}", e));
  }
  rows.add("e_out, worst of e_in 0.1-0.9", w, "input e (physics.md 1.2 damping)", "-");
}

// ---- oblique and spinning impacts (Chung & Ooi tests 4-8) ----------------------------------

struct Rebound {
  Vec3 v, omega;
};

/// Sphere (material m, radius R) hits the plane z = 0 (material wm) with velocity v0 and spin w0;
/// dt = t_c / 500; returns the state after separation.
Rebound wallImpact(const Material& m, const Material& wm, double R, const Vec3& v0, const Vec3& w0, double e, double mu) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  World w(s);
  const MaterialId id = w.addMaterial(m);
  const MaterialId wid = w.addMaterial(wm);
  w.setInteraction(id, wid, interaction(e, mu));
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), wid));
  const double vn = -v0.z();
  const HertzImpact h = hertzImpact(sphereMass(m.density, R), R, eStarOf(m, wm), vn);
  ok(w.setTimeStep(h.contactTime / 500.0));
  const double gap = 0.2 * h.deltaMax;
  const BodyIndex b = w.addSphere(Vec3(0, 0, R + gap), R, id, v0);
  w.setBodyVelocity(b, v0, w0);
  ok(w.advance(gap / vn + 1.5 * h.contactTime));
  const auto view = w.view();
  if (!(view.bodies.position[0].z() > R)) throw CaseFailure(fmt::format("{}: the sphere is still on the wall", m.name));
  return {view.bodies.velocity[0], view.bodies.angularVelocity[0]};
}

void caseChungOoi4(Rows& rows) {
  const double v = 3.9, e = 0.98, mu = 0.092, R = 2.5e-3;
  Worst et, spin, vz;
  double et45 = cNaN, spin45 = cNaN;
  for (double thetaDeg : {40.0, 45.0, 60.0, 80.0}) {
    const double th = thetaDeg * cPi / 180.0;
    const Rebound r = wallImpact(cAlOxide, cAlAlloy, R, Vec3(v * std::sin(th), 0, -v * std::cos(th)), Vec3::Zero(), e, mu);
    const std::string where = fmt::format("worst at theta = {:.0f} deg", thetaDeg);
    const double etObt = r.v.x() / (v * std::sin(th));
    et.consider(1.0 - mu * (1.0 + e) / std::tan(th), etObt, 0.02, where);
    spin.consider(2.5 * mu * (1.0 + e) * v * std::cos(th) / R, std::abs(r.omega.y()), 0.02, where);
    vz.consider(e * v * std::cos(th), r.v.z(), 0.01, where);
    if (thetaDeg == 45.0) {
      et45 = etObt;
      spin45 = std::abs(r.omega.y());
    }
  }
  const std::string src = "Chung & Ooi 2011 test 4, sliding";
  rows.add("e_t at theta = 45 deg", 0.818, et45, 0.02, "Chung & Ooi 2011 test 4 (published)", "-");
  rows.add("rebound spin at theta = 45 deg", 502.0, spin45, 0.02, "Chung & Ooi 2011 test 4 (published)", "rad/s");
  rows.add("e_t = 1 - mu(1+e)cot(theta), theta 40-80", et, src, "-");
  rows.add("spin 2.5 mu(1+e)v cos(theta)/R, theta 40-80", spin, src, "rad/s");
  rows.add("normal rebound e v_n, theta 40-80", vz, src, "m/s");
}

void caseChungOoi5(Rows& rows) {
  const double vn = 5.0, mu = 0.3, R = 10e-6;
  for (const Material* m : {&cSteel, &cPolyethylene}) {
    Worst psi, spin;
    for (double psi1 : {10.0, 14.0, 20.0}) {
      const Rebound r = wallImpact(*m, *m, R, Vec3(psi1 * mu * vn, 0, -vn), Vec3::Zero(), 1.0, mu);
      const double vcp = r.v.x() - r.omega.y() * R;  // contact point velocity along x: v + omega x (-R z)
      const std::string where = fmt::format("worst at Psi1 = {:.0f}", psi1);
      // Psi2 is a difference of two O(Psi1) terms: the tolerance is 2 % of Psi1 (the soft
      // polyethylene deforms by a few % of R, which shortens the lever arm of the friction).
      psi.consider(psi1 - 7.0, vcp / (mu * r.v.z()), 0.02 * psi1 / (psi1 - 7.0), where);
      spin.consider(5.0, std::abs(R * r.omega.y() / (mu * vn)), 0.02, where);
    }
    const std::string src = "Chung & Ooi 2011 test 5, sliding";
    rows.add(fmt::format("Psi2 = Psi1 - 7, Psi1 10-20 ({})", m->name), psi, src, "-");
    rows.add(fmt::format("R omega'/(mu v_n) = 5 ({})", m->name), spin, src, "-");
  }
}

void caseChungOoi6(Rows& rows) {
  const double vn = 0.2, mu = 0.4, e = 0.5, R = 0.1;
  for (const Material* m : {&cAlAlloy, &cNylon}) {
    Worst beta, vz;
    for (double w0 : {6.0, 10.0, 21.0}) {
      const Rebound r = wallImpact(*m, *m, R, Vec3(0, 0, -vn), Vec3(0, w0, 0), e, mu);
      const double vcp0 = -w0 * R, vcp1 = r.v.x() - r.omega.y() * R;
      const double chi = 3.5 * mu * (1.0 + e) * vn / std::abs(vcp0);
      const std::string where = fmt::format("worst at omega0 = {:.0f} rad/s", w0);
      beta.consider(chi - 1.0, -vcp1 / vcp0, 0.02, where);
      vz.consider(e * vn, r.v.z(), 0.01, where);
    }
    const std::string src = "Chung & Ooi 2011 test 6, sliding";
    rows.add(fmt::format("beta = chi - 1, omega0 6-21 ({})", m->name), beta, src, "-");
    rows.add(fmt::format("normal rebound e v_n ({})", m->name), vz, src, "m/s");
  }
}

void caseChungOoi7(Rows& rows) {
  const double v = 0.2, R = 0.1, e = 0.5, mu = 0.4;
  for (const Material* m : {&cAlAlloy, &cCopper}) {
    Worst spin, vt, vrel;
    for (double w0 : {0.175, 5.0, 22.0}) {
      WorldSettings s;
      s.gravity = Vec3::Zero();
      World w(s);
      const MaterialId id = w.addMaterial(*m);
      w.setInteraction(id, id, interaction(e, mu));
      const HertzImpact h = hertzImpact(0.5 * sphereMass(m->density, R), 0.5 * R, eStarOf(*m, *m), 2.0 * v);
      ok(w.setTimeStep(h.contactTime / 500.0));
      const double gap = 0.2 * h.deltaMax;
      const BodyIndex a = w.addSphere(Vec3(-R - gap, 0, 0), R, id);
      const BodyIndex b = w.addSphere(Vec3(R + gap, 0, 0), R, id);
      w.setBodyVelocity(a, Vec3(v, 0, 0), Vec3(0, 0, w0));
      w.setBodyVelocity(b, Vec3(-v, 0, 0), Vec3(0, 0, -w0));
      ok(w.advance(gap / v + 1.5 * h.contactTime));
      const auto view = w.view();
      const std::string where = fmt::format("worst at omega = {:g} rad/s", w0);
      const double dw = std::max(std::abs(view.bodies.angularVelocity[0].z() - w0), std::abs(view.bodies.angularVelocity[1].z() + w0));
      spin.consider(0.0, dw / w0, 1e-6, where);
      vt.consider(0.0, std::max(std::abs(view.bodies.velocity[0].y()), std::abs(view.bodies.velocity[1].y())), 1e-9, where);
      vrel.consider(2.0 * e * v, view.bodies.velocity[1].x() - view.bodies.velocity[0].x(), 0.01, where);
    }
    const std::string src = "Chung & Ooi 2011 test 7, no slip";
    rows.add(fmt::format("spin change / spin ({})", m->name), spin, src + ": spins kept", "-");
    rows.add(fmt::format("tangential velocity ({})", m->name), vt, src, "m/s");
    rows.add(fmt::format("normal rebound 2 e v ({})", m->name), vrel, src, "m/s");
  }
}

void caseChungOoi8(Rows& rows) {
  const double vn = 0.2, mu = 0.4, e = 0.5, R = 0.1, R2 = 0.5;
  for (const Material* m : {&cAlAlloy, &cNylon}) {
    Worst beta, vz;
    for (double w0 : {6.0, 21.0}) {
      WorldSettings s;
      s.gravity = Vec3::Zero();
      World w(s);
      const MaterialId id = w.addMaterial(*m);
      w.setInteraction(id, id, interaction(e, mu));
      const HertzImpact h = hertzImpact(sphereMass(m->density, R), R * R2 / (R + R2), eStarOf(*m, *m), vn);
      ok(w.setTimeStep(h.contactTime / 500.0));
      const double gap = 0.2 * h.deltaMax;
      w.addSphere(Vec3(0, 0, -R2), R2, id, Vec3::Zero(), true);
      const BodyIndex b = w.addSphere(Vec3(0, 0, R + gap), R, id);
      w.setBodyVelocity(b, Vec3(0, 0, -vn), Vec3(0, w0, 0));
      ok(w.advance(gap / vn + 1.5 * h.contactTime));
      const auto view = w.view();
      const Vec3 v1 = view.bodies.velocity[1], w1 = view.bodies.angularVelocity[1];
      const double vcp0 = -w0 * R, vcp1 = v1.x() - w1.y() * R;
      const double chi = 3.5 * mu * (1.0 + e) * vn / std::abs(vcp0);
      const std::string where = fmt::format("worst at omega0 = {:.0f} rad/s", w0);
      beta.consider(chi - 1.0, -vcp1 / vcp0, 0.02, where);
      vz.consider(e * vn, v1.z(), 0.01, where);
    }
    const std::string src = "Chung & Ooi 2011 test 8, sliding";
    rows.add(fmt::format("beta = chi - 1, omega0 6-21 ({})", m->name), beta, src, "-");
    rows.add(fmt::format("normal rebound e v_n ({})", m->name), vz, src, "m/s");
  }
}

// ---- energy ----------------------------------------------------------------------------------

void caseEnergy(Rows& rows) {
  WorldSettings s;
  s.timeStep = 1e-5;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soft", 1e7, 0.3, 1000));
  w.setInteraction(id, id, interaction(1.0, 0.0));
  addBoxWalls(w, id, 0.05, true);
  Lcg rnd{42};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        w.addSphere(Vec3(0.006 + 0.0125 * i, 0.006 + 0.0125 * j, 0.006 + 0.0125 * k), 0.004, id,
                    Vec3(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5));
  ok(w.step());
  const double e0 = w.energy().total();
  std::size_t contactSteps = 0;
  for (int k = 1; k < 100000; ++k) {
    ok(w.step());
    contactSteps += w.activeContactCount() > 0 ? 1 : 0;
  }
  const Energy e = w.energy();
  rows.require(contactSteps > 10000, "collisions in more than 1e4 of the 1e5 steps");
  rows.add("total energy after 1e5 steps", e0, e.total(), 1e-3, "conservation (e = 1, mu = 0)", "J");
  rows.add("dissipated energy / initial", 0.0, std::abs(e.dissipated) / e0, 1e-3, "conservation (e = 1, mu = 0)", "-");
}

// ---- JKR ---------------------------------------------------------------------------------------

/// EDEM's JKR curve (physics.md 2.1, 2.3) in the scaled contact radius u = a / L,
/// L = (pi gamma R*^2 / E*)^(1/3): delta = (L^2/R*)(u^2 - 2 sqrt(u)), F = pi gamma R* (4/3 u^3 - 4 u^1.5).
struct JkrCurve {
  double gamma, eStar, rStar;
  double length() const { return std::cbrt(cPi * gamma * rStar * rStar / eStar); }
  double overlap(double u) const { return length() * length() / rStar * (u * u - 2.0 * std::sqrt(u)); }
  double force(double u) const { return cPi * gamma * rStar * (4.0 / 3.0 * u * u * u - 4.0 * std::pow(u, 1.5)); }
  /// u on the stable branch (u^3 > 1/4, where delta(u) increases) with delta(u) = delta.
  double uAtOverlap(double delta) const { return bisect(std::cbrt(0.25), [&](double u) { return overlap(u); }, delta); }
  /// u on the branch where F increases (u^3 > 9/4) with F(u) = f.
  double uAtForce(double f) const { return bisect(std::cbrt(2.25), [&](double u) { return force(u); }, f); }
  /// EDEM's break overlap delta_c from a_c = [(9 pi gamma R*^2/(2E*))(3/4 - 1/sqrt 2)]^(1/3) (physics.md 2.3).
  double breakOverlap() const {
    const double ac = std::cbrt(9.0 * cPi * gamma * rStar * rStar / (2.0 * eStar) * (0.75 - 1.0 / std::sqrt(2.0)));
    return ac * ac / rStar - std::sqrt(4.0 * cPi * gamma * ac / eStar);
  }
  template <class F>
  static double bisect(double lo, F f, double target) {
    double hi = 2.0 * lo;
    while (f(hi) < target) hi *= 2.0;
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) < target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

}  // namespace

Material jkrMaterial() { return materialE("soft", 1e7, 0.3, 1100); }

World jkrWorld(double delta, const Vec3& g, double e, JkrVersion version) {
  WorldSettings s;
  s.gravity = g;
  s.timeStep = 2e-6;
  s.jkrVersion = version;
  World w(s);
  const MaterialId id = w.addMaterial(jkrMaterial());
  InteractionParams ip = interaction(e, 0.5);
  ip.surfaceEnergy = cJkrGamma;
  w.setInteraction(id, id, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  w.addSphere(Vec3(0, 0, cJkrR - delta), cJkrR, id);
  return w;
}

namespace {

const Material cSoft = jkrMaterial();

JkrCurve jkrCurve() { return {cJkrGamma, eStarOf(cSoft, cSoft), cJkrR}; }

/// Normal force of the plane on the sphere (along +z) at overlap delta, first step. e = 1 (no
/// contact damping): the sphere starts to move within that step, and with damping the force
/// would include c_n v (0.1 % at a^3 = 16 L^3 with dt = 2e-6 s).
double jkrForceAt(double delta) {
  World w = jkrWorld(delta, Vec3::Zero(), 1.0, JkrVersion::V1);
  ok(w.step());
  return -w.wallLoad(0).force.z();
}

void caseJkrCurve(Rows& rows) {
  const JkrCurve c = jkrCurve();
  const double unit = cPi * cJkrGamma * cJkrR;
  const std::string src = "EDEM JKR F(a), delta(a) (physics.md 2.3)";
  const double uMax = std::cbrt(2.25), uLoad = std::cbrt(16.0);
  rows.add("F / (pi gamma R*) at first touch (delta = 0)", -8.0 / 3.0, jkrForceAt(0.0) / unit, 1e-3, src + ": -8/3", "-");
  rows.add("F / (pi gamma R*) at max attraction", c.force(uMax) / unit, jkrForceAt(c.overlap(uMax)) / unit, 1e-3, src + ": -3", "-");
  rows.add("F / (pi gamma R*) loaded, a^3 = 16 L^3", c.force(uLoad) / unit, jkrForceAt(c.overlap(uLoad)) / unit, 1e-3, src + ": 16/3", "-");
  const double dc = c.breakOverlap();
  rows.add("F / (pi gamma R*) at 0.98 delta_c", c.force(c.uAtOverlap(0.98 * dc)) / unit, jkrForceAt(0.98 * dc) / unit, 1e-3,
           src + ", stable branch", "-");
  rows.add("F / (pi gamma R*) beyond delta_c (1.02)", 0.0, jkrForceAt(1.02 * dc) / unit, 1e-9, "EDEM JKR V1 break at delta_c", "-");
}

void caseJkrPullOff(Rows& rows) {
  const JkrCurve c = jkrCurve();
  const double m = sphereMass(cSoft.density, cJkrR);
  const double fMax = 3.0 * cPi * cJkrGamma * cJkrR;
  const double uMax = std::cbrt(2.25);
  // A constant pull (gravity away from the plane) from rest at the equilibrium of that pull, or at
  // the max-attraction point when there is none; detached = 0.1 mm off the plane after 0.2 s.
  auto detaches = [&](double pull) {
    const double delta = pull < fMax ? c.overlap(c.uAtForce(-pull)) : c.overlap(uMax);
    World w = jkrWorld(delta, Vec3(0, 0, pull / m));
    ok(w.advance(0.2));
    return w.view().bodies.position[0].z() > cJkrR + 1e-4;
  };
  double lo = 0.5 * fMax, hi = 1.5 * fMax;
  if (detaches(lo) || !detaches(hi)) throw CaseFailure("pull-off: the bracket [0.5, 1.5] x 3 pi gamma R* does not bracket detachment");
  for (int k = 0; k < 11; ++k) {
    const double mid = 0.5 * (lo + hi);
    (detaches(mid) ? hi : lo) = mid;
  }
  rows.add("pull-off force (bisection of a constant pull)", fMax, 0.5 * (lo + hi), 0.01,
           "EDEM JKR curve minimum 3 pi gamma R* (physics.md 2.3)", "N", fmt::format("bracket [{:.5g}, {:.5g}] N", lo, hi));
}

void caseJkrResting(Rows& rows) {
  const JkrCurve c = jkrCurve();
  const double mg = sphereMass(cSoft.density, cJkrR) * cG;
  World w = jkrWorld(0.0, Vec3(0, 0, -cG));
  ok(w.advance(0.3));
  const double delta = cJkrR - w.view().bodies.position[0].z();
  rows.add("resting overlap under gravity", c.overlap(c.uAtForce(mg)), delta, 0.01, "EDEM JKR curve at F = m g (physics.md 2)", "m");
  rows.add("residual vertical speed", 0.0, std::abs(w.view().bodies.velocity[0].z()), 1e-6, "at rest", "m/s");
}

}  // namespace

// ---- bonds -----------------------------------------------------------------------------------

Material bondMaterial() { return materialE("rock", 1e8, 0.25, 2500); }

BondParams bondParams() {
  BondParams b;
  b.normalStiffnessPerArea = 1e10;
  b.shearStiffnessPerArea = 5e9;
  b.criticalNormalStress = 2e5;
  b.criticalShearStress = 1e5;
  b.radiusScale = 1.0;
  b.contactRadiusScale = 1.1;
  b.formationTime = 0.0;
  return b;
}

World bondedPair(double v, double w) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 1e-7;
  World world(s);
  const MaterialId id = world.addMaterial(bondMaterial());
  InteractionParams ip = interaction(0.5, 0.5);
  ip.bond = bondParams();
  world.setInteraction(id, id, ip);
  world.addSphere(Vec3(-cBondR - 0.5 * cBondGap, 0, 0), cBondR, id);
  world.addSphere(Vec3(cBondR + 0.5 * cBondGap, 0, 0), cBondR, id);
  world.setBodyVelocity(0, Vec3(-v, 0, 0), Vec3(-w, 0, 0));
  world.setBodyVelocity(1, Vec3(v, 0, 0), Vec3(w, 0, 0));
  return world;
}

namespace {

const Material cRock = bondMaterial();

void caseBondElastic(Rows& rows) {
  const BondParams bp = bondParams();
  const double area = cPi * cBondR * cBondR, J = cPi * std::pow(cBondR, 4) / 2.0;
  const double k = bp.normalStiffnessPerArea * area, kt = bp.shearStiffnessPerArea * J;
  const double mass = sphereMass(cRock.density, cBondR);
  const double mStar = 0.5 * mass, iStar = 0.5 * 0.4 * mass * cBondR * cBondR;  // reduced mass and moment
  // Axial: relative motion x'' = -k/m* x; the relative velocity first reverses at a quarter
  // period, at the maximum stretch 2v sqrt(m*/k). Amplitudes stay far below the strength.
  {
    const double v = 0.01;
    World w = bondedPair(v, 0.0);
    ok(w.step());
    rows.require(w.bondCount() == 1, "one bond formed");
    double prev = 2.0 * v, tQuarter = -1.0, maxGap = 0.0;
    for (int n = 0; n < 200000 && tQuarter < 0.0; ++n) {
      ok(w.step());
      const auto view = w.view();
      const double vr = view.bodies.velocity[1].x() - view.bodies.velocity[0].x();
      maxGap = std::max(maxGap, view.bodies.position[1].x() - view.bodies.position[0].x() - 2.0 * cBondR - cBondGap);
      if (prev > 0.0 && vr <= 0.0) tQuarter = w.time();
      prev = vr;
    }
    const std::string src = "analytic k = S_n A (physics.md 3)";
    rows.add("axial quarter period", 0.5 * cPi * std::sqrt(mStar / k), tQuarter, 0.01, src, "s");
    rows.add("axial max stretch", 2.0 * v * std::sqrt(mStar / k), maxGap, 0.01, src, "m");
    rows.add("broken bonds (axial)", 0.0, static_cast<double>(w.brokenBondCount()), 0.0, "intact below sigma_c", "-");
  }
  // Twist about the bond axis: relative angle theta'' = -k_t/I* theta with k_t = S_t J.
  {
    const double spin = 0.05;  // well below the critical twist rate (about 0.22 rad/s)
    World w = bondedPair(0.0, spin);
    double prev = 2.0 * spin, tQuarter = -1.0;
    for (int n = 0; n < 200000 && tQuarter < 0.0; ++n) {
      ok(w.step());
      const auto view = w.view();
      const double wr = view.bodies.angularVelocity[1].x() - view.bodies.angularVelocity[0].x();
      if (prev > 0.0 && wr <= 0.0) tQuarter = w.time();
      prev = wr;
    }
    rows.add("twist quarter period", 0.5 * cPi * std::sqrt(iStar / kt), tQuarter, 0.01, "analytic k_t = S_t J (physics.md 3)", "s");
  }
}

/// Largest load on body 1 while the bond is intact, for a pair pulled (v) or twisted (w) apart;
/// `torque` selects |bodyTorque| instead of |bodyForce|. Returns {max load, broke}.
std::pair<double, bool> peakIntactLoad(double v, double w, bool torque, double duration) {
  World world = bondedPair(v, w);
  double peak = 0.0;
  const auto steps = static_cast<int>(duration / world.timeStep());
  for (int n = 0; n < steps; ++n) {
    ok(world.step());
    if (world.brokenBondCount() > 0) return {peak, true};
    peak = std::max(peak, torque ? world.bodyTorque(1).norm() : world.bodyForce(1).norm());
  }
  return {peak, false};
}

void caseBondTension(Rows& rows) {
  // Pulled apart at +-v the bond force peaks at 2 v sqrt(k m*); at 1.02 x the critical speed it
  // breaks, and the largest force it carried is sigma_c A (to one step's increment).
  const BondParams bp = bondParams();
  const double area = cPi * cBondR * cBondR, k = bp.normalStiffnessPerArea * area;
  const double mStar = 0.5 * sphereMass(cRock.density, cBondR);
  const double vCrit = bp.criticalNormalStress * area / std::sqrt(k * mStar) / 2.0;
  const double period = 2.0 * cPi * std::sqrt(mStar / k);
  const auto [peak, broke] = peakIntactLoad(1.02 * vCrit, 0.0, false, period);
  rows.require(broke, "the bond breaks at 1.02 x the critical pull speed");
  rows.add("largest normal stress carried before break", bp.criticalNormalStress, peak / area, 0.01, "sigma_c (physics.md 3)", "Pa");
  const auto [peakBelow, brokeBelow] = peakIntactLoad(0.99 * vCrit, 0.0, false, period);
  rows.add("broken bonds at 0.99 x critical pull", 0.0, brokeBelow ? 1.0 : 0.0, 0.0, "sigma_c not reached", "-",
           fmt::format("peak stress {:.4g} Pa", peakBelow / area));
}

void caseBondShear(Rows& rows) {
  // Counter-rotating about the bond axis at +-w: the twisting moment peaks at 2 w sqrt(S_t J I*);
  // the shear stress M R_B / J reaches tau_c at the critical spin.
  const BondParams bp = bondParams();
  const double J = cPi * std::pow(cBondR, 4) / 2.0, kt = bp.shearStiffnessPerArea * J;
  const double iStar = 0.5 * 0.4 * sphereMass(cRock.density, cBondR) * cBondR * cBondR;
  const double wCrit = bp.criticalShearStress * J / cBondR / std::sqrt(kt * iStar) / 2.0;
  const double period = 2.0 * cPi * std::sqrt(iStar / kt);
  const auto [peak, broke] = peakIntactLoad(0.0, 1.02 * wCrit, true, period);
  rows.require(broke, "the bond breaks at 1.02 x the critical twist rate");
  rows.add("largest shear stress carried before break", bp.criticalShearStress, peak * cBondR / J, 0.01, "tau_c (physics.md 3)", "Pa");
  const auto [peakBelow, brokeBelow] = peakIntactLoad(0.0, 0.99 * wCrit, true, period);
  rows.add("broken bonds at 0.99 x critical twist", 0.0, brokeBelow ? 1.0 : 0.0, 0.0, "tau_c not reached", "-",
           fmt::format("peak stress {:.4g} Pa", peakBelow * cBondR / J));
}

}  // namespace

// ---- rolling resistance ----------------------------------------------------------------------

World sphereOnIncline(double thetaDeg, const InteractionParams& ip) {
  const double th = thetaDeg * cPi / 180.0;
  WorldSettings s;
  s.gravity = Vec3(cG * std::sin(th), 0.0, -cG * std::cos(th));
  s.timeStep = cRollingDt;
  World w(s);
  const Material m = seedMaterial();
  const MaterialId id = w.addMaterial(m);
  w.setInteraction(id, id, ip);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  const double R = cRollingR;
  const double delta = hertzOverlap(sphereMass(m.density, R) * cG * std::cos(th), eStarOf(m, m), R);
  w.addSphere(Vec3(0, 0, R - delta), R, id);
  return w;
}

RollingRun rollOnPlane(double thetaDeg, double v0, double muR, RollingModel model, double duration) {
  InteractionParams ip = interaction(0.3, 0.9, muR);
  ip.rolling = model;
  ip.rollingDamping = 0.3;
  World w = sphereOnIncline(thetaDeg, ip);
  const double R = cRollingR;
  w.setBodyVelocity(0, Vec3(v0, 0, 0), Vec3(0, v0 / R, 0));
  RollingRun r;
  ok(w.advance(0.01));
  r.v0 = w.view().bodies.velocity[0].x();
  const double x0 = w.view().bodies.position[0].x(), t0 = w.time();
  double lastSign = 0.0;
  const auto steps = static_cast<int>(std::lround(duration / cRollingDt));
  const double thr = 1e-3 * std::max(std::abs(v0) / R, 1.0);  // a flip needs 1e-3 of the rolling rate
  for (int k = 0; k < steps; ++k) {
    ok(w.step());
    const double wy = w.view().bodies.angularVelocity[0].y();
    const double sg = wy > thr ? 1.0 : (wy < -thr ? -1.0 : 0.0);
    if (k > steps / 2) r.maxLateSpin = std::max(r.maxLateSpin, std::abs(wy));
    if (sg != 0.0 && lastSign != 0.0 && sg != lastSign && k > steps / 2) ++r.spinFlips;
    if (sg != 0.0) lastSign = sg;
  }
  r.v1 = w.view().bodies.velocity[0].x();
  r.t = w.time() - t0;
  r.displacement = w.view().bodies.position[0].x() - x0;
  return r;
}

namespace {

void caseRollingPlane(Rows& rows) {
  const double muR = 0.05;
  const RollingRun r = rollOnPlane(0.0, 0.3, muR, RollingModel::ConstantTorque, 0.2);
  rows.require(r.v1 > 0.0, "still rolling at the end");
  rows.add("deceleration on a level plane, mu_r = 0.05", 5.0 / 7.0 * muR * cG, (r.v0 - r.v1) / r.t, 0.01,
           "analytic 5/7 mu_r g (type A)", "m/s^2");
}

void caseRollingIncline(Rows& rows) {
  const double th = cPi / 4.0;
  for (double muR : {0.0, 0.1, 0.3}) {
    const RollingRun r = rollOnPlane(45.0, 0.0, muR, RollingModel::ConstantTorque, 0.05);
    rows.add(fmt::format("acceleration on 45 deg, mu_r = {:g}", muR), 5.0 / 7.0 * cG * (std::sin(th) - muR * std::cos(th)),
             (r.v1 - r.v0) / r.t, 0.01, "analytic 5/7 g (sin - mu_r cos)", "m/s^2");
  }
}

void caseRollingRest(Rows& rows) {
  // "Stays put" up to the time discretisation: type A creeps downhill at a constant speed of about
  // 2.5 g sin(theta) dt (3.9 um/s at dt = 2e-6 s, halving with dt, with or without the torque cap),
  // so the tolerance is 10 steps of free acceleration, 10 g sin(theta) dt; type C stops exactly.
  const double muR = 0.1;
  const double shallow = 0.8 * std::atan(muR);
  for (RollingModel model : {RollingModel::ConstantTorque, RollingModel::Epsd}) {
    const RollingRun r = rollOnPlane(shallow * 180.0 / cPi, 0.0, muR, model, 0.2);
    const char* name = model == RollingModel::ConstantTorque ? "A" : "C";
    rows.add(fmt::format("speed after 0.2 s at 0.8 atan(mu_r), type {}", name), 0.0, std::abs(r.v1), 10.0 * cG * std::sin(shallow) * cRollingDt,
             "at rest below atan(mu_r) (tol 10 g sin dt)", "m/s", fmt::format("moved {:.3g} m in 0.2 s", r.displacement));
  }
  // Steeper than atan(mu_r) it rolls (type A): at 5/7 g (sin - mu_r cos).
  const double steep = 1.3 * std::atan(muR);
  const RollingRun r = rollOnPlane(steep * 180.0 / cPi, 0.0, muR, RollingModel::ConstantTorque, 0.2);
  rows.add("acceleration at 1.3 atan(mu_r), type A", 5.0 / 7.0 * cG * (std::sin(steep) - muR * std::cos(steep)), (r.v1 - r.v0) / r.t,
           0.01, "analytic 5/7 g (sin - mu_r cos)", "m/s^2");
}

void caseRollingTypeC(Rows& rows) {
  const double v0 = 0.05, R = 0.005;
  const RollingRun r = rollOnPlane(0.0, v0, 0.1, RollingModel::Epsd, 0.3);
  const std::string src = "type C settles (Ai et al. 2011)";
  rows.add("speed after 0.3 s", 0.0, std::abs(r.v1), 1e-4, src, "m/s");
  rows.add("spin reversals in the second half", 0.0, r.spinFlips, 0.0, src + ": no oscillation", "-");
  rows.add("largest spin in the second half", 0.0, r.maxLateSpin, 1e-3 * v0 / R, src, "rad/s");
}

}  // namespace

// ---- clumps ----------------------------------------------------------------------------------

ClumpTemplate asymmetricClump() {
  ClumpTemplate t;
  t.name = "asym";
  t.centres = {Vec3(0, 0, 0), Vec3(0.004, 0.001, 0), Vec3(-0.001, 0.003, 0.002)};
  t.radii = {0.003, 0.002, 0.0015};
  return t;
}

World spinningClump(const Vec3& omega0) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.timeStep = 1e-5;
  World w(s);
  const MaterialId id = w.addMaterial(seedMaterial());
  w.addClump(asymmetricClump(), id, Pose::Identity(), Vec3::Zero(), omega0);
  return w;
}

Vec3 eulerRk4(Vec3 w, const Vec3& I, double t, int n) {
  const double h = t / n;
  auto f = [&](const Vec3& x) { return Vec3(I.cwiseProduct(x).cross(x).cwiseQuotient(I)); };
  for (int k = 0; k < n; ++k) {
    const Vec3 k1 = f(w), k2 = f(w + 0.5 * h * k1), k3 = f(w + 0.5 * h * k2), k4 = f(w + h * k3);
    w += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return w;
}

namespace {

void caseClumpPrecession(Rows& rows) {
  const Vec3 omega0(20.0, 3.0, -7.0);
  World w = spinningClump(omega0);
  const BodyIndex b = 0;
  const Vec3 I = w.bodyInertia(b);
  rows.require(I.x() < I.y() && I.y() < I.z(), "three different principal moments");
  const Vec3 wb0 = w.view().bodies.orientation[0].conjugate() * omega0;
  const double e0 = w.energy().rotational;
  const Vec3 L0 = w.bodyAngularMomentum(b);
  for (int k = 0; k < 100000; ++k) ok(w.step());
  const auto view = w.view();
  const Vec3 wBody = view.bodies.orientation[0].conjugate() * view.bodies.angularVelocity[0];
  const Vec3 wExpect = eulerRk4(wb0, I, w.time(), 200000);
  rows.require((wBody - wb0).norm() > 0.1 * wb0.norm(), "the spin axis precesses (non-trivial motion)");
  rows.add("|w - w_RK4| / |w_RK4| after 1e5 steps", 0.0, (wBody - wExpect).norm() / wExpect.norm(), 1e-4,
           "RK4 of Euler's equations", "-");
  rows.add("rotational energy after 1e5 steps", e0, w.energy().rotational, 1e-6, "conservation (torque-free)", "J");
  rows.add("|L - L0| / |L0| after 1e5 steps", 0.0, (w.bodyAngularMomentum(b) - L0).norm() / L0.norm(), 1e-9,
           "conservation (torque-free)", "-");
}

}  // namespace

double clumpSlide(double thetaDeg, double mu, double duration) {
  ClumpTemplate t;
  t.name = "tri";
  const double r = 0.002, a = 0.003;
  t.centres = {Vec3(a, 0, 0), Vec3(-0.5 * a, 0.866 * a, 0), Vec3(-0.5 * a, -0.866 * a, 0)};
  t.radii = {r, r, r};
  const double th = thetaDeg * cPi / 180.0;
  WorldSettings s;
  s.gravity = Vec3(cG * std::sin(th), 0.0, -cG * std::cos(th));
  s.timeStep = 2e-6;
  World w(s);
  const MaterialId id = w.addMaterial(seedMaterial());
  w.setInteraction(id, id, interaction(0.3, mu));
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id));
  w.addClump(t, id, Pose(Eigen::Translation3d(0, 0, r - 1e-6)));
  ok(w.advance(0.05));
  const double x0 = w.view().bodies.position[0].x();
  ok(w.advance(duration));
  return w.view().bodies.position[0].x() - x0;
}

namespace {

void caseClumpIncline(Rows& rows) {
  // Bisection of the tilt at which the clump slides (moves more than 10 um in 0.1 s).
  const double mu = 0.4, thetaC = std::atan(mu) * 180.0 / cPi;
  auto slides = [&](double deg) { return clumpSlide(deg, mu, 0.1) > 1e-5; };
  double lo = thetaC - 2.0, hi = thetaC + 2.0;
  if (slides(lo) || !slides(hi)) throw CaseFailure("clump incline: atan(mu) +- 2 deg does not bracket the slip");
  for (int k = 0; k < 5; ++k) {
    const double mid = 0.5 * (lo + hi);
    (slides(mid) ? hi : lo) = mid;
  }
  rows.add("slip angle of a 3-sphere clump, mu = 0.4", thetaC, 0.5 * (lo + hi), 0.5 / thetaC, "tan(theta) = mu (within 0.5 deg)",
           "deg", fmt::format("bracket [{:.3f}, {:.3f}] deg", lo, hi));
}

/// Exact volume, first moment and second moments of the union of balls R at the origin and r at
/// (0, 0, d) (|R - r| < d < R + r) by slices: at height z the union's cross-section is the larger
/// of the two discs, which are equal at the plane of the intersection circle. 5-point Gauss-
/// Legendre is exact for these degree <= 4 polynomials.
struct UnionMoments {
  double volume = 0.0, zc = 0.0, axial = 0.0, transverse = 0.0;  // unit density, about the COM
};
UnionMoments twoSphereUnion(double R, double r, double d) {
  const double x1 = (d * d + R * R - r * r) / (2.0 * d);
  const double gx[] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640, 0.9061798459386640};
  const double gw[] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665, 0.2369268850561891, 0.2369268850561891};
  double vol = 0.0, m1 = 0.0, m2 = 0.0, rho4 = 0.0;
  auto slab = [&](double z0, double z1, auto rho2) {
    const double h = 0.5 * (z1 - z0), c = 0.5 * (z1 + z0);
    for (int k = 0; k < 5; ++k) {
      const double z = c + h * gx[k], a = rho2(z), wk = gw[k] * h * cPi;
      vol += wk * a;
      m1 += wk * a * z;
      m2 += wk * a * z * z;
      rho4 += wk * a * a;
    }
  };
  slab(-R, x1, [&](double z) { return R * R - z * z; });
  slab(x1, d + r, [&](double z) { return r * r - (z - d) * (z - d); });
  UnionMoments u;
  u.volume = vol;
  u.zc = m1 / vol;
  u.axial = 0.5 * rho4;                                // int (x^2 + y^2) dV = int pi rho^4 / 2 dz
  u.transverse = 0.25 * rho4 + m2 - vol * u.zc * u.zc;  // int (x^2 + (z - zc)^2) dV
  return u;
}

void caseClumpMass(Rows& rows) {
  const double R = 1.2e-3, r = 0.8e-3, d = 1.5e-3, rho = 1000.0;
  ClumpTemplate t;
  t.name = "pair";
  t.centres = {Vec3(0, 0, 0), Vec3(0, 0, d)};
  t.radii = {R, r};
  World w;
  const MaterialId id = w.addMaterial(materialE("m", 1e8, 0.3, rho));
  const BodyIndex b = w.addClump(t, id, Pose::Identity());
  const UnionMoments u = twoSphereUnion(R, r, d);
  Vec3 I = w.bodyInertia(b);
  std::sort(I.data(), I.data() + 3);
  const std::string src = "exact two-sphere union (slice integrals)";
  rows.add("mass of a two-sphere clump", rho * u.volume, w.view().bodies.mass[at(b)], 0.01, src, "kg");
  rows.add("axial moment of inertia", rho * u.axial, I[0], 0.01, src, "kg m^2");
  Worst transverse;
  transverse.consider(rho * u.transverse, I[1], 0.01, "worst of the two");
  transverse.consider(rho * u.transverse, I[2], 0.01, "worst of the two");
  rows.add("transverse moments of inertia", transverse, src, "kg m^2");
}

// ---- walls -----------------------------------------------------------------------------------

void caseWallMoving(Rows& rows) {
  WorldSettings s;
  s.timeStep = 2e-6;
  World w(s);
  const MaterialId id = w.addMaterial(cSeed);
  w.setInteraction(id, id, interaction(0.5, 0.5, 0.05));
  WallDef d = planeWall(Vec3::UnitZ(), Vec3::Zero(), id, "belt");
  const double vb = 0.05;
  d.motion = [vb](double t) {
    WallState st;
    st.pose = Pose(Eigen::Translation3d(vb * t, 0.0, 0.0));
    st.velocity = Vec3(vb, 0.0, 0.0);
    return st;
  };
  w.addWall(d);
  const double R = 0.004;
  const BodyIndex b = w.addSphere(Vec3(0, 0, R), R, id);
  ok(w.advance(0.2));
  rows.add("sphere speed on a belt after 0.2 s", vb, w.view().bodies.velocity[at(b)].x(), 0.01, "belt speed", "m/s");
}

void caseWallServo(Rows& rows) {
  WorldSettings s;
  s.timeStep = 2e-6;
  World w(s);
  const MaterialId id = w.addMaterial(cSeed);
  w.addWall(planeWall(Vec3::UnitZ(), Vec3::Zero(), id, "floor"));
  const double R = 0.004;
  for (int c = 0; c < 2; ++c)  // two columns of three spheres between the floor and the platen
    for (int k = 0; k < 3; ++k) w.addSphere(Vec3(0.01 * c, 0, R + 2 * R * k), R, id);
  const WallIndex li = w.addWall(planeWall(-Vec3::UnitZ(), Vec3(0, 0, 6 * R + 0.0005), id, "platen"));
  ServoSettings servo;
  servo.axis = Vec3::UnitZ();  // the particles push the platen along +z
  servo.targetForce = 2.0;
  servo.gain = 5e-3;
  servo.maxSpeed = 0.05;
  w.setWallServo(li, servo);
  ok(w.advance(0.15));
  double fMin = 1e300, fMax = -1e300;
  for (int k = 0; k < 5000; ++k) {
    ok(w.step());
    const double f = w.wallLoad(li).force.z();
    fMin = std::min(fMin, f);
    fMax = std::max(fMax, f);
  }
  const double weight = 6.0 * sphereMass(cSeed.density, R) * cG;
  rows.add("platen force, lowest of the last 5000 steps", servo.targetForce, fMin, 0.01, "servo target", "N");
  rows.add("platen force, highest of the last 5000 steps", servo.targetForce, fMax, 0.01, "servo target", "N");
  rows.add("floor force", servo.targetForce + weight, -w.wallLoad(0).force.z(), 0.01, "target + weight of 6 spheres", "N");
}

}  // namespace

// ---- determinism and checkpoints ---------------------------------------------------------------

World makeBed(int threads, bool record, MultiContact mode, const WorldSettings& base) {
  WorldSettings s = base;
  s.multiContact = mode;
  s.timeStep = 1e-5;
  s.threads = threads;
  s.recordContacts = record;
  World w(s);
  const MaterialId id = w.addMaterial(materialE("soil", 6.552e6, 0.2, 1950));
  w.setInteraction(id, id, interaction(0.3, 0.5, 0.03));
  addBoxWalls(w, id, 0.03, false);
  Lcg rnd{7};
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 7; ++k) {
        const double x = 0.002 + 0.004 * i + 0.0003 * rnd(), y = 0.002 + 0.004 * j + 0.0003 * rnd();
        w.addSphere(Vec3(x, y, 0.002 + 0.0036 * k), 0.0014 + 0.0003 * rnd(), id);
      }
  ClumpTemplate t;
  t.name = "pair";
  t.centres = {Vec3(-0.0008, 0, 0), Vec3(0.0008, 0, 0)};
  t.radii = {0.0012, 0.0010};
  for (int c = 0; c < 20; ++c) {
    const Vec3 spin(rnd(), rnd(), rnd());
    w.addClump(t, id, Pose(Eigen::Translation3d(0.003 + 0.0012 * c, 0.015, 0.03 + 0.003 * (c % 3))), Vec3::Zero(), spin);
  }
  return w;
}

std::vector<double> stateWords(const World& w) {
  const WorldView v = w.view();
  std::vector<double> out;
  for (std::size_t k = 0; k < v.bodies.size(); ++k) {
    for (int d = 0; d < 3; ++d) {
      out.push_back(v.bodies.position[k][d]);
      out.push_back(v.bodies.velocity[k][d]);
      out.push_back(v.bodies.angularVelocity[k][d]);
    }
    out.push_back(v.bodies.orientation[k].w());
    out.push_back(v.bodies.orientation[k].x());
    out.push_back(v.bodies.orientation[k].y());
    out.push_back(v.bodies.orientation[k].z());
  }
  return out;
}

double differingWords(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return static_cast<double>(std::max(a.size(), b.size()));
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) n += std::memcmp(&a[k], &b[k], sizeof(double)) != 0 ? 1 : 0;
  return static_cast<double>(n);
}

namespace {

void caseDeterminism(Rows& rows) {
  auto run = [](bool record) {
    World w = makeBed(1, record);
    ok(w.advance(0.03));
    return std::make_pair(stateWords(w), w.activeContactCount());
  };
  const auto [ref, contacts] = run(false);
  rows.require(contacts > 100, "more than 100 contacts in the bed");
  const std::string src = "bit-identical (deterministic engine)";
  rows.add("differing state words, run 2 vs run 1", 0.0, differingWords(run(false).first, ref), 0.0, src, "-");
  rows.add("differing state words, contacts recorded", 0.0, differingWords(run(true).first, ref), 0.0, src, "-");
}

/// Checkpoint of the bed at `t` s (1 thread) in a temporary file; removed by the destructor.
struct BedCheckpoint {
  std::filesystem::path path;
  explicit BedCheckpoint(double t, const std::string& tag)
      : path(std::filesystem::temp_directory_path() / fmt::format("seedlab-verify-{}-{}.ckpt", ::getpid(), tag)) {
    World w = makeBed(1);
    ok(w.advance(t));
    ok(w.saveCheckpoint(path.string()));
  }
  ~BedCheckpoint() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
  BedCheckpoint(const BedCheckpoint&) = delete;
  BedCheckpoint& operator=(const BedCheckpoint&) = delete;
};

void caseDeterminismThreads(Rows& rows) {
  // From the bed at 0.02 s (settling, many contacts), 300 steps with 1 and with 2 OpenMP threads.
  // Short because two threads on a loaded or one-core machine wait for each other at every step.
  const BedCheckpoint ckpt(0.02, "threads");
  auto run = [&](int threads) {
    World w = makeBed(threads);
    ok(w.loadCheckpoint(ckpt.path.string()));
    ok(w.advance(0.003));
    return std::make_pair(stateWords(w), w.activeContactCount());
  };
  const auto [ref, contacts] = run(1);
  rows.require(contacts > 100, "more than 100 contacts in the bed");
  rows.add("differing state words, 2 threads vs 1", 0.0, differingWords(run(2).first, ref), 0.0, "bit-identical for any thread count", "-");
}

void caseCheckpoint(Rows& rows) {
  World a = makeBed(1);
  ok(a.advance(0.02));
  const BedCheckpoint ckpt(0.01, "restart");
  World b = makeBed(1);
  ok(b.loadCheckpoint(ckpt.path.string()));
  ok(b.advance(0.01));
  rows.add("step count after restart", static_cast<double>(a.stepCount()), static_cast<double>(b.stepCount()), 0.0,
           "uninterrupted run", "-");
  rows.add("differing state words after restart", 0.0, differingWords(stateWords(a), stateWords(b)), 0.0,
           "uninterrupted run (exact checkpoint)", "-");
}

// ---- the table of cases ------------------------------------------------------------------------

struct Case {
  CaseInfo info;
  void (*run)(Rows&);
};

const std::vector<Case>& allCases() {
  static const std::vector<Case> cases = {
      {{"chung_ooi_1", "two glass / limestone spheres R = 10 mm head-on at +-10 m/s, e = 1 (Hertz)", false}, caseChungOoi1},
      {{"chung_ooi_2", "Al / Mg alloy sphere R = 0.1 m on a rigid wall at 0.2 m/s, e = 1 (Hertz)", false}, caseChungOoi2},
      {{"chung_ooi_3", "Al oxide / cast iron sphere R = 2.5 mm on a rigid wall at 3.9 m/s, e = 0.1-1", false}, caseChungOoi3},
      {{"chung_ooi_4", "oblique impact on a wall, 3.9 m/s at 40-80 deg, e = 0.98, mu = 0.092", false}, caseChungOoi4},
      {{"chung_ooi_5", "impact with tangential velocity, v_n = 5 m/s, Psi1 = 10-20, mu = 0.3", false}, caseChungOoi5},
      {{"chung_ooi_6", "spinning sphere on a wall, v_n = 0.2 m/s, omega0 = 6-21 rad/s, mu = 0.4", false}, caseChungOoi6},
      {{"chung_ooi_7", "two spheres with opposite spins and no slip, +-0.2 m/s, e = 0.5", false}, caseChungOoi7},
      {{"chung_ooi_8", "spinning sphere on a fixed sphere R2 = 0.5 m, v_n = 0.2 m/s, mu = 0.4", false}, caseChungOoi8},
      {{"restitution_wall", "sphere on a wall of the same soft material, e = 0.1-0.9, dt = t_c/400", false}, caseRestitutionWall},
      {{"restitution_sphere", "two Al oxide spheres head-on, e = 0.1-0.9, dt = t_c/400", false}, caseRestitutionSphere},
      {{"energy", "64 spheres in a closed box, e = 1, no friction, 1e5 steps of 1e-5 s", false}, caseEnergy},
      {{"jkr_curve", "JKR sphere on a plane: force at the key overlaps of the F(delta) curve", false}, caseJkrCurve},
      {{"jkr_pull_off", "JKR sphere pulled from a plane by a constant force (bisection)", true}, caseJkrPullOff},
      {{"jkr_resting", "JKR sphere resting on a plane under gravity", false}, caseJkrResting},
      {{"bond_elastic", "two bonded spheres: axial and twist oscillation periods", false}, caseBondElastic},
      {{"bond_tension", "two bonded spheres pulled apart around the critical speed", false}, caseBondTension},
      {{"bond_shear", "two bonded spheres twisted apart around the critical spin", false}, caseBondShear},
      {{"rolling_plane", "sphere rolling on a level plane, type A, mu_r = 0.05", false}, caseRollingPlane},
      {{"rolling_incline", "sphere rolling down a 45 deg incline, type A, mu_r = 0, 0.1, 0.3", false}, caseRollingIncline},
      {{"rolling_rest", "sphere at rest on a slope below and above atan(mu_r), types A and C", false}, caseRollingRest},
      {{"rolling_type_c", "sphere rolling to a stop with type C (EPSD) resistance", false}, caseRollingTypeC},
      {{"clump_precession", "torque-free asymmetric 3-sphere clump, 1e5 steps", false}, caseClumpPrecession},
      {{"clump_incline", "flat 3-sphere clump on a tilted plane, mu = 0.4 (bisection of the slip angle)", true}, caseClumpIncline},
      {{"clump_mass", "two-sphere clump: mass and inertia of the voxel-integrated union", false}, caseClumpMass},
      {{"wall_moving", "sphere carried by a moving floor (belt) at 0.05 m/s", false}, caseWallMoving},
      {{"wall_servo", "servo platen on two columns of spheres, target 2 N", false}, caseWallServo},
      {{"determinism", "settling bed of 343 spheres and 20 clumps, 3000 steps, run again", false}, caseDeterminism},
      {{"determinism_threads", "settling bed: 300 steps with 1 and with 2 OpenMP threads", true}, caseDeterminismThreads},
      {{"checkpoint", "settling bed: checkpoint at 0.01 s, restart, continue to 0.02 s", false}, caseCheckpoint},
  };
  return cases;
}

}  // namespace

bool matchesFilter(const std::string& name, const std::string& filter) {
  if (filter.empty()) return true;
  std::size_t start = 0;
  while (start <= filter.size()) {  // comma-separated substrings, any of them
    const std::size_t end = std::min(filter.find(',', start), filter.size());
    const std::string part = filter.substr(start, end - start);
    if (!part.empty() && name.find(part) != std::string::npos) return true;
    start = end + 1;
  }
  return false;
}

double relativeError(double obtained, double expected) {
  const double diff = std::abs(obtained - expected);
  return expected == 0.0 ? diff : diff / std::abs(expected);
}

CaseResult makeResult(std::string name, std::string quantity, double expected, double obtained, double tolerance,
                      std::string source, std::string unit, std::string detail) {
  CaseResult r;
  r.name = std::move(name);
  r.quantity = std::move(quantity);
  r.expected = expected;
  r.source = std::move(source);
  r.obtained = obtained;
  r.relError = relativeError(obtained, expected);
  r.tolerance = tolerance;
  r.pass = r.relError <= tolerance;  // false for NaN
  r.unit = std::move(unit);
  r.detail = std::move(detail);
  return r;
}

std::vector<CaseInfo> listCases() {
  std::vector<CaseInfo> out;
  for (const Case& c : allCases()) out.push_back(c.info);
  return out;
}

std::vector<CaseResult> runCases(const std::string& filter, const ProgressFn& progress) {
  RunOptions o;
  o.filter = filter;
  return runCases(o, progress);
}

std::vector<CaseResult> runCases(const RunOptions& options, const ProgressFn& progress) {
  std::vector<const Case*> selected;
  for (const Case& c : allCases())
    if (matchesFilter(c.info.name, options.filter) && !(options.quick && c.info.slow)) selected.push_back(&c);
  std::vector<CaseResult> out;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const Case& c = *selected[i];
    if (progress) progress(c.info, i, selected.size());
    const auto t0 = std::chrono::steady_clock::now();
    Rows rows(c.info.name, options.toleranceScale);
    std::vector<CaseResult> got;
    try {
      c.run(rows);
      got = rows.take();
    } catch (const std::exception& e) {
      got = rows.take();
      got.push_back(makeResult(c.info.name, "case ran to the end", 1.0, cNaN, 0.0, "set-up", "-", e.what()));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (CaseResult& r : got) {
      r.seconds = seconds;
      out.push_back(std::move(r));
    }
  }
  return out;
}

}  // namespace dem::verify
