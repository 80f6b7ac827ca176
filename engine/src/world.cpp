// World::step is the readable script of the step (style.md 2):
//   integrate (first half) -> walls -> spheres follow bodies -> broad phase (only when something
//   moved more than half the skin) -> contact forces -> integrate (second half) -> checks.
// Each phase is a free function over the stores, in its own file pair, and is timed.
#include "dem/world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "air_drag.hpp"
#include "bonds.hpp"
#include "broad_phase.hpp"
#include "contact_forces.hpp"
#include "dem/timestep.hpp"
#include "integrate.hpp"
#include "models/contact_law.hpp"
#include "models/normal_hertz.hpp"
#include "models/rolling_cdt.hpp"
#include "world_impl.hpp"

namespace dem {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Kinematic groups at time t: exact rigid motion of their fixed bodies (World::addKinematicGroup).
void moveKinematicBodies(WorldImpl& w, double t) {
  BodyStore& b = w.bodies;
  for (const auto& g : w.kinematic) {
    const WallState m = g.motion(t);
    for (std::size_t i = 0; i < g.bodies.size(); ++i) {
      const auto k = static_cast<std::size_t>(g.bodies[i]);
      const Pose p = m.pose * g.local[i];
      b.position[k] = p.translation();
      b.orientation[k] = Quat(p.linear()).normalized();
      b.velocity[k] = m.velocity + m.angularVelocity.cross(b.position[k] - m.pose.translation());
      b.angularVelocity[k] = m.angularVelocity;
      moveBodySpheres(b, w.spheres, k);
    }
  }
}

void checkMaterial(const Material& m) {
  if (!(m.density > 0.0)) throw std::invalid_argument(fmt::format("material '{}': density {} must be > 0 kg/m^3", m.name, m.density));
  if (!(m.shearModulus > 0.0)) throw std::invalid_argument(fmt::format("material '{}': shear modulus {} must be > 0 Pa", m.name, m.shearModulus));
  if (!(m.poisson >= 0.0 && m.poisson < 0.5)) throw std::invalid_argument(fmt::format("material '{}': Poisson ratio {} must be in [0, 0.5)", m.name, m.poisson));
}

void checkInteraction(const InteractionParams& p) {
  if (!(p.restitution > 0.0 && p.restitution <= 1.0)) throw std::invalid_argument(fmt::format("interaction: restitution {} must be in (0, 1]", p.restitution));
  if (!(p.staticFriction >= 0.0)) throw std::invalid_argument(fmt::format("interaction: static friction {} must be >= 0", p.staticFriction));
  if (!(p.rollingFriction >= 0.0)) throw std::invalid_argument(fmt::format("interaction: rolling friction {} must be >= 0", p.rollingFriction));
  if (!(p.rollingDamping >= 0.0)) throw std::invalid_argument(fmt::format("interaction: rolling damping {} must be >= 0", p.rollingDamping));
  if (!(p.surfaceEnergy >= 0.0)) throw std::invalid_argument(fmt::format("interaction: surface energy {} must be >= 0 J/m^2", p.surfaceEnergy));
  if (p.bond) {
    if (auto ok = models::checkBondParams(*p.bond); !ok) throw std::invalid_argument("interaction: " + ok.error());
    if (!(p.bond->contactRadiusScale >= 1.0)) throw std::invalid_argument(fmt::format("interaction: bond contact radius scale {} must be >= 1", p.bond->contactRadiusScale));
  }
}

double rotationAngle(const Mat3& a, const Mat3& b) {
  const Eigen::AngleAxisd aa(a * b.transpose());
  return std::abs(aa.angle());
}

}  // namespace

void WorldImpl::rebuildTable() {
  const std::size_t n = materials.size();
  table.count = n;
  table.params.assign(n * n, models::PairParams{});
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) {
      const InteractionParams ip = interactions[a][b].value_or(InteractionParams{});
      models::PairParams& p = table.params[a * n + b];
      p.eStar = effectiveYoungs(materials[a], materials[b]);
      p.gStar = effectiveShear(materials[a], materials[b]);
      p.dampFactor = models::restitutionDampingFactor(ip.restitution);
      p.tangentialDampRatio = std::sqrt(4.0 * p.gStar / p.eStar);
      p.mu = ip.staticFriction;
      p.muR = ip.rollingFriction;
      p.etaR = ip.rollingDamping;
      p.gamma = ip.surfaceEnergy;
      p.clip = settings.tensileClipping;
      p.rescale = settings.rescaleTangential;
      p.torqueCap = settings.rollingTorqueCap;
      p.coulomb = static_cast<models::Coulomb>(settings.coulomb);
      const RollingModel rm = ip.rollingFriction > 0.0 ? ip.rolling : RollingModel::None;
      const bool jkr = ip.surfaceEnergy > 0.0;
      p.jkrV2 = settings.jkrVersion == JkrVersion::V2;
      switch (rm) {
        case RollingModel::None: p.law = jkr ? models::LawId::HertzJkrNoRolling : models::LawId::HertzNoRolling; break;
        case RollingModel::ConstantTorque: p.law = jkr ? models::LawId::HertzJkrCdt : models::LawId::HertzCdt; break;
        case RollingModel::Epsd: p.law = jkr ? models::LawId::HertzJkrEpsd : models::LawId::HertzEpsd; break;
      }
    }
  }
  table.columns.build(table.params);
  table.batchable.clear();
  table.anyTypeC = table.anyJkr = false;
  for (const auto& q : table.params) {
    table.batchable.push_back(models::batchable(q) ? 1 : models::jkrBatchable(q) ? 2 : 0);
    table.anyTypeC |= q.law == models::LawId::HertzEpsd || q.law == models::LawId::HertzJkrEpsd;
    table.anyJkr |= models::isJkrLaw(q.law);
  }
  mergeCos = std::cos(settings.mergeAngle * M_PI / 180.0);
  bondTable.assign(n * n, std::nullopt);
  if (bondFormed.size() != n * n) bondFormed.assign(n * n, 0);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a; b < n; ++b)
      if (interactions[a][b] && interactions[a][b]->bond) bondTable[a * n + b] = interactions[a][b]->bond;
  const std::size_t nq = bondTable.size();
  bondParams.assign(4 * nq, 0.0);
  for (std::size_t q = 0; q < nq; ++q)
    if (const auto& p = bondTable[q]) {
      bondParams[q] = p->normalStiffnessPerArea, bondParams[nq + q] = p->shearStiffnessPerArea;
      bondParams[2 * nq + q] = p->criticalNormalStress, bondParams[3 * nq + q] = p->criticalShearStress;
    }
  tableDirty = false;
}

void WorldImpl::shrink() {
  auto all = [](auto&... v) { (v.shrink_to_fit(), ...); };
  SphereStore& s = spheres;
  all(s.position, s.motion, s.simple, s.comOffset, s.radius, s.invMass, s.inertia, s.body, s.material, s.localOffset,
      s.force, s.torque, positionAtBuild);
  BodyStore& b = bodies;
  all(b.position, b.velocity, b.orientation, b.angularMomentum, b.angularVelocity, b.force, b.torque, b.mass, b.inertia, b.fixed, b.simple,
      b.firstSphere, b.sphereCount);
}

// 0.4 R_min, about the peer benchmark's 0.5 mm for R = 1.35 mm. The skin changes when the lists are
// rebuilt, not the results (a listed pair that does not touch adds nothing). Measured against
// 0.1 R_min, with the same instrument readings to the bit: piling box (quick) 30.0 -> 18.8 s,
// direct shear (quick) 575 -> 370 s; drop tower, tilting box and ramp unchanged.
double WorldImpl::autoSkin() const {
  return 0.4 * minRadius;
}

World::World(const WorldSettings& s) : mImpl(std::make_unique<WorldImpl>()) {
  if (!(s.timeStep > 0.0)) throw std::invalid_argument(fmt::format("WorldSettings.timeStep {} must be > 0 s", s.timeStep));
  if (s.threads < 1) throw std::invalid_argument(fmt::format("WorldSettings.threads {} must be >= 1", s.threads));
  if (s.skin < 0.0) throw std::invalid_argument(fmt::format("WorldSettings.skin {} must be >= 0 m", s.skin));
  if (s.prefetchSpheres < 0)
    throw std::invalid_argument(fmt::format("WorldSettings.prefetchSpheres {} must be >= 0 (0 = always prefetch)", s.prefetchSpheres));
  if (!s.threadShares.empty()) {
    if (s.threadShares.size() != static_cast<std::size_t>(s.threads))
      throw std::invalid_argument(fmt::format("WorldSettings.threadShares has {} entries for {} threads (one each, or none)", s.threadShares.size(), s.threads));
    double total = 0.0;
    for (double x : s.threadShares) {
      if (!(x > 0.0 && std::isfinite(x))) throw std::invalid_argument(fmt::format("WorldSettings.threadShares entry {} must be > 0", x));
      total += x;
    }
    for (double x : s.threadShares) mImpl->balance.share.push_back(x / total);
  }
  mImpl->settings = s;
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const WorldSettings& World::settings() const { return mImpl->settings; }

MaterialId World::addMaterial(const Material& m) {
  checkMaterial(m);
  auto& w = *mImpl;
  w.materials.push_back(m);
  for (auto& row : w.interactions) row.emplace_back();
  w.interactions.emplace_back(w.materials.size());
  w.tableDirty = true;
  w.dtChecked = false;
  return static_cast<MaterialId>(w.materials.size() - 1);
}

void World::setInteraction(MaterialId a, MaterialId b, const InteractionParams& p) {
  auto& w = *mImpl;
  const auto n = static_cast<MaterialId>(w.materials.size());
  if (a < 0 || b < 0 || a >= n || b >= n) throw std::invalid_argument(fmt::format("setInteraction: material ids ({}, {}) out of range [0, {})", a, b, n));
  checkInteraction(p);
  w.interactions[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)] = p;
  w.interactions[static_cast<std::size_t>(b)][static_cast<std::size_t>(a)] = p;
  w.tableDirty = true;
  w.needRebuild = true;  // the detection reach (JKR) may change
}

const Material& World::material(MaterialId m) const { return mImpl->materials.at(static_cast<std::size_t>(m)); }
std::size_t World::materialCount() const { return mImpl->materials.size(); }

namespace {

BodyIndex pushBody(WorldImpl& w, const Vec3& x, const Quat& q, const Vec3& v, const Vec3& omega, double mass, const Vec3& inertia,
                   bool fixed, bool simple, std::size_t nSpheres) {
  BodyStore& b = w.bodies;
  const auto idx = static_cast<BodyIndex>(b.size());
  b.position.push_back(x);
  b.velocity.push_back(fixed ? Vec3(Vec3::Zero()) : v);
  b.orientation.push_back(q.normalized());
  const Mat3 R = q.normalized().toRotationMatrix();
  const Vec3 wb = R.transpose() * omega;
  const Vec3 L = fixed ? Vec3(Vec3::Zero()) : Vec3(R * inertia.cwiseProduct(wb));
  b.angularMomentum.push_back(L);
  b.angularVelocity.push_back(fixed ? Vec3(Vec3::Zero()) : omega);
  b.force.push_back(Vec3::Zero());
  b.torque.push_back(Vec3::Zero());
  b.mass.push_back(mass);
  b.inertia.push_back(inertia);
  b.fixed.push_back(fixed ? 1 : 0);
  b.simple.push_back(simple ? 1 : 0);
  b.firstSphere.push_back(static_cast<std::int32_t>(w.spheres.size()));
  b.sphereCount.push_back(static_cast<std::int32_t>(nSpheres));
  return idx;
}

void pushSphere(WorldImpl& w, BodyIndex body, const Vec3& local, double radius, MaterialId m) {
  SphereStore& s = w.spheres;
  const BodyStore& b = w.bodies;
  const auto bi = static_cast<std::size_t>(body);
  const Vec3 off = b.orientation[bi] * local;
  s.position.push_back(b.position[bi] + off);
  models::SphereMotion& mo = s.motion.emplace_back();
  mo.velocity = b.velocity[bi] + b.angularVelocity[bi].cross(off);
  mo.omega = b.angularVelocity[bi];
  mo.omegaMag = mo.omega.norm();
  mo.omegaInv = models::CdtRolling::inverseSpin(mo.omegaMag);
  s.simple.push_back(b.simple[bi]);
  s.comOffset.push_back(off);
  s.radius.push_back(radius);
  s.invMass.push_back(b.fixed[bi] ? 0.0 : 1.0 / b.mass[bi]);
  s.inertia.push_back(b.fixed[bi] ? 0.0 : b.inertia[bi].minCoeff());
  s.body.push_back(body);
  s.material.push_back(m);
  s.localOffset.push_back(local);
  s.force.push_back(Vec3::Zero());
  s.torque.push_back(Vec3::Zero());
  w.positionAtBuild.push_back(s.position.back());
  w.minRadius = (w.minRadius == 0.0) ? radius : std::min(w.minRadius, radius);
}

void particlesChanged(WorldImpl& w) {
  w.needRebuild = true;
  w.forcesValid = false;
  w.dtChecked = false;
}

}  // namespace

void World::noteChange() {
  // Keep the dissipation counted so far across a change of the particle set or velocities.
  if (mImpl->forcesValid && mImpl->stepCount > 0) mImpl->dissipatedCarry = energy().dissipated;
  mImpl->forcesValid = false;
  mImpl->liveValid = false;
}

BodyIndex World::addSphere(const Vec3& centre, double radius, MaterialId m, const Vec3& velocity, bool fixed) {
  noteChange();
  auto& w = *mImpl;
  if (m < 0 || static_cast<std::size_t>(m) >= w.materials.size()) throw std::invalid_argument(fmt::format("addSphere: material id {} out of range [0, {})", m, w.materials.size()));
  if (!(radius > 0.0)) throw std::invalid_argument(fmt::format("addSphere: radius {} must be > 0 m", radius));
  const double mass = w.materials[static_cast<std::size_t>(m)].density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  const double I = 0.4 * mass * radius * radius;
  const BodyIndex b = pushBody(w, centre, Quat::Identity(), velocity, Vec3::Zero(), mass, Vec3::Constant(I), fixed, true, 1);
  pushSphere(w, b, Vec3::Zero(), radius, m);
  particlesChanged(w);
  return b;
}

BodyIndex World::addClump(const ClumpTemplate& t, MaterialId m, const Pose& pose, const Vec3& velocity, const Vec3& angularVelocity,
                          bool fixed) {
  auto& w = *mImpl;
  if (m < 0 || static_cast<std::size_t>(m) >= w.materials.size()) throw std::invalid_argument(fmt::format("addClump: material id {} out of range [0, {})", m, w.materials.size()));
  const MassProperties mp = computeMassProperties(t, w.materials[static_cast<std::size_t>(m)].density);
  return addClump(t, mp, m, pose, velocity, angularVelocity, fixed);
}

BodyIndex World::addClump(const ClumpTemplate& t, const MassProperties& mp, MaterialId m, const Pose& pose, const Vec3& velocity,
                          const Vec3& angularVelocity, bool fixed) {
  noteChange();
  auto& w = *mImpl;
  if (m < 0 || static_cast<std::size_t>(m) >= w.materials.size()) throw std::invalid_argument(fmt::format("addClump: material id {} out of range [0, {})", m, w.materials.size()));
  if (t.size() == 0 || t.centres.size() != t.radii.size()) throw std::invalid_argument(fmt::format("addClump: template '{}' needs matching, non-empty centres and radii", t.name));
  for (double r : t.radii) if (!(r > 0.0)) throw std::invalid_argument(fmt::format("addClump: template '{}' has radius {} (must be > 0 m)", t.name, r));
  if (!(mp.mass > 0.0) || !(mp.principalMoments.minCoeff() > 0.0)) throw std::invalid_argument(fmt::format("addClump: template '{}' has non-positive mass or moments", t.name));
  const ClumpTemplate pt = toPrincipalFrame(t, mp);
  const Vec3 com = pose * mp.centreOfMass;
  Mat3 axes = mp.principalAxes;
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  const Quat q(Mat3(pose.linear() * axes));
  const BodyIndex b = pushBody(w, com, q, velocity, angularVelocity, mp.mass, mp.principalMoments, fixed, false, pt.size());
  for (std::size_t k = 0; k < pt.size(); ++k) pushSphere(w, b, pt.centres[k], pt.radii[k], m);
  particlesChanged(w);
  return b;
}

WallIndex World::addWall(WallDef def) {
  auto& w = *mImpl;
  if (def.material < 0 || static_cast<std::size_t>(def.material) >= w.materials.size())
    throw std::invalid_argument(fmt::format("addWall: wall '{}' material id {} out of range [0, {})", def.name, def.material, w.materials.size()));
  auto motion = def.motion;
  w.walls.push_back(makeWallData(std::move(def)));
  const auto idx = static_cast<WallIndex>(w.walls.size() - 1);
  if (motion) {
    w.walls.back().def.motion = motion;
    w.walls.back().state = motion(w.time);
    w.walls.back().refresh();
  }
  w.walls.back().poseAtBuild = w.walls.back().state.pose;
  w.needRebuild = true;
  w.forcesValid = false;
  return idx;
}

void World::setWallMotion(WallIndex wi, std::function<WallState(double)> motion) {
  auto& w = *mImpl;
  WallData& wall = w.walls.at(static_cast<std::size_t>(wi));
  wall.def.motion = std::move(motion);
  wall.servo.reset();
  if (wall.def.motion) { wall.state = wall.def.motion(w.time); wall.refresh(); }
  else { wall.state.velocity.setZero(); wall.state.angularVelocity.setZero(); }
}

void World::addKinematicGroup(const std::vector<BodyIndex>& bodies, std::function<WallState(double)> motion) {
  auto& w = *mImpl;
  if (!motion) throw std::invalid_argument("addKinematicGroup: empty motion function");
  KinematicGroup g;
  const WallState now = motion(w.time);
  const Pose inv = now.pose.inverse();
  for (BodyIndex bi : bodies) {
    const auto k = static_cast<std::size_t>(bi);
    if (bi < 0 || k >= w.bodies.size()) throw std::invalid_argument(fmt::format("addKinematicGroup: body {} out of range", bi));
    if (!w.bodies.fixed[k]) throw std::invalid_argument(fmt::format("addKinematicGroup: body {} is not fixed (only fixed bodies can follow a prescribed motion)", bi));
    Pose p = Pose::Identity();
    p.linear() = w.bodies.orientation[k].toRotationMatrix();
    p.translation() = w.bodies.position[k];
    g.bodies.push_back(bi);
    g.local.push_back(inv * p);
  }
  g.motion = std::move(motion);
  w.kinematic.push_back(std::move(g));
  moveKinematicBodies(w, w.time);
  w.forcesValid = false;
  w.liveValid = false;
}

void World::setWallServo(WallIndex wi, const ServoSettings& s) {
  auto& w = *mImpl;
  WallData& wall = w.walls.at(static_cast<std::size_t>(wi));
  if (const std::string e = servoSettingsError(s); !e.empty()) throw std::invalid_argument("setWallServo: " + e);
  ServoSettings c = s;
  c.axis.normalize();
  wall.servo = c;
  wall.def.motion = nullptr;
  wall.state.angularVelocity.setZero();
}

std::size_t World::wallCount() const { return mImpl->walls.size(); }

void World::setBodyFixed(BodyIndex bi, bool fixed) {
  noteChange();
  auto& w = *mImpl;
  BodyStore& b = w.bodies;
  const auto k = static_cast<std::size_t>(bi);
  if (bi < 0 || k >= b.size()) throw std::invalid_argument(fmt::format("setBodyFixed: body {} out of range", bi));
  b.fixed[k] = fixed ? 1 : 0;
  if (fixed) {
    b.velocity[k].setZero();
    b.angularMomentum[k].setZero();
    b.angularVelocity[k].setZero();
  }
  const auto first = static_cast<std::size_t>(b.firstSphere[k]);
  for (std::size_t e = first; e < first + static_cast<std::size_t>(b.sphereCount[k]); ++e) {
    w.spheres.invMass[e] = fixed ? 0.0 : 1.0 / b.mass[k];
    w.spheres.inertia[e] = fixed ? 0.0 : b.inertia[k].minCoeff();
  }
  updateSpheresFromBodies(b, w.spheres, 1);
  w.needRebuild = true;
  w.forcesValid = false;
}

void World::setBodyVelocity(BodyIndex bi, const Vec3& v, const Vec3& omega) {
  noteChange();
  auto& w = *mImpl;
  BodyStore& b = w.bodies;
  const auto k = static_cast<std::size_t>(bi);
  if (bi < 0 || k >= b.size()) throw std::invalid_argument(fmt::format("setBodyVelocity: body {} out of range", bi));
  if (b.fixed[k]) return;
  b.velocity[k] = v;
  const Mat3 R = b.orientation[k].toRotationMatrix();
  b.angularMomentum[k] = R * b.inertia[k].cwiseProduct(R.transpose() * omega);
  b.angularVelocity[k] = omega;
  updateSpheresFromBodies(b, w.spheres, 1);
  w.forcesValid = false;
}

void World::setBodyPose(BodyIndex bi, const Vec3& x, const Quat& q) {
  noteChange();
  auto& w = *mImpl;
  BodyStore& b = w.bodies;
  const auto k = static_cast<std::size_t>(bi);
  if (bi < 0 || k >= b.size()) throw std::invalid_argument(fmt::format("setBodyPose: body {} out of range", bi));
  const Vec3 wb = b.orientation[k].toRotationMatrix().transpose() * b.angularVelocity[k];
  b.position[k] = x;
  b.orientation[k] = q.normalized();
  const Mat3 R = b.orientation[k].toRotationMatrix();
  b.angularVelocity[k] = R * wb;
  b.angularMomentum[k] = R * b.inertia[k].cwiseProduct(wb);
  updateSpheresFromBodies(b, w.spheres, 1);
  w.needRebuild = true;
  w.forcesValid = false;
}

std::size_t World::freezeOutside(const Vec3& lo, const Vec3& hi) {
  std::size_t count = 0;
  for (std::size_t k = 0; k < mImpl->bodies.size(); ++k) {
    const Vec3& x = mImpl->bodies.position[k];
    if (mImpl->bodies.fixed[k]) continue;
    if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) {
      setBodyFixed(static_cast<BodyIndex>(k), true);
      ++count;
    }
  }
  return count;
}

namespace {

/// v[k] = old v[from[k]] for every k.
template <class T>
void permute(std::vector<T>& v, const std::vector<std::size_t>& from) {
  std::vector<T> out;
  out.reserve(from.size());
  for (const std::size_t k : from) out.push_back(v[k]);
  v.swap(out);
}

}  // namespace

std::vector<BodyIndex> World::sortBodies() {
  WorldImpl& w = *mImpl;
  if (w.stepCount > 0) throw std::logic_error(fmt::format("sortBodies: the world has already taken {} steps (sort before the first)", w.stepCount));
  BodyStore& b = w.bodies;
  SphereStore& s = w.spheres;
  const std::size_t nb = b.size(), ns = s.size();
  std::vector<BodyIndex> newIndex(nb);
  if (nb == 0) return newIndex;
  // Cells of the largest diameter over the bodies' bounding box; the axes by extent.
  const double h = 2.0 * *std::max_element(s.radius.begin(), s.radius.end());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& x : b.position)
    if (x.allFinite()) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  if (!(lo.array() <= hi.array()).all()) lo = hi = Vec3::Zero();
  std::array<int, 3> axes{0, 1, 2};
  const Vec3 extent = hi - lo;
  std::stable_sort(axes.begin(), axes.end(), [&](int p, int q) { return extent[p] > extent[q]; });
  // A body at a non-finite position (which the first step would report) goes last.
  auto cell = [&](std::size_t k, int a) {
    const double c = std::floor((b.position[k][a] - lo[a]) / h);
    return c >= 0.0 && c < 0x1p62 ? static_cast<std::int64_t>(c) : std::int64_t{1} << 62;
  };
  std::vector<std::array<std::int64_t, 3>> key(nb);
  for (std::size_t k = 0; k < nb; ++k) key[k] = {cell(k, axes[0]), cell(k, axes[1]), cell(k, axes[2])};
  std::vector<std::size_t> order(nb);  // old index of each new body
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) { return key[p] < key[q]; });
  // The spheres follow their bodies, each body's spheres in their order.
  std::vector<std::size_t> sphereFrom;
  sphereFrom.reserve(ns);
  std::vector<std::int32_t> first(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const std::size_t o = order[k];
    newIndex[o] = static_cast<BodyIndex>(k);
    first[k] = static_cast<std::int32_t>(sphereFrom.size());
    for (std::int32_t e = 0; e < b.sphereCount[o]; ++e) sphereFrom.push_back(static_cast<std::size_t>(b.firstSphere[o] + e));
  }
  b.forEachColumn([&](auto& c) { permute(c, order); });
  b.firstSphere = std::move(first);
  s.forEachColumn([&](auto& c) { permute(c, sphereFrom); });
  permute(w.positionAtBuild, sphereFrom);
  for (BodyIndex& x : s.body) x = newIndex[static_cast<std::size_t>(x)];
  for (KinematicGroup& g : w.kinematic)
    for (BodyIndex& x : g.bodies) x = newIndex[static_cast<std::size_t>(x)];
  // Nothing has stepped: no contact history to carry over; the lists are built again.
  w.pairs = {}, w.oldPairs = {}, w.history = {}, w.oldHistory = {};
  w.wallPairs = {}, w.oldWallPairs = {}, w.wallHistory.clear(), w.oldWallHistory.clear();
  w.bondOwnerRanges = 0, w.merged.clear(), w.events.clear();
  noteChange();
  particlesChanged(w);
  return newIndex;
}

double World::rayleighStep() const {
  const auto& w = *mImpl;
  double best = 0.0;
  for (std::size_t k = 0; k < w.spheres.size(); ++k) {
    const double t = rayleighTimeStep(w.materials[static_cast<std::size_t>(w.spheres.material[k])], w.spheres.radius[k]);
    if (best == 0.0 || t < best) best = t;
  }
  return best;
}

namespace {

std::expected<void, std::string> checkDt(const WorldImpl& w, double dt) {
  // Smallest Rayleigh step over the (material, radius) combinations present.
  std::size_t worst = 0;
  double best = 0.0;
  for (std::size_t k = 0; k < w.spheres.size(); ++k) {
    const double t = rayleighTimeStep(w.materials[static_cast<std::size_t>(w.spheres.material[k])], w.spheres.radius[k]);
    if (best == 0.0 || t < best) { best = t; worst = k; }
  }
  if (best == 0.0) return {};
  return checkTimeStep(dt, w.materials[static_cast<std::size_t>(w.spheres.material[worst])], w.spheres.radius[worst], w.settings.maxStableFraction);
}

void rebuildNeighbours(WorldImpl& w) {
  const auto t0 = Clock::now();
  if (w.skin <= 0.0) w.skin = w.settings.skin > 0.0 ? w.settings.skin : w.autoSkin();
  // JKR pairs interact down to delta_c < 0: the neighbour lists reach that far beyond touch.
  double rMax = 0.0;
  for (double r : w.spheres.radius) rMax = std::max(rMax, r);
  w.reach = 0.0;
  for (const auto& p : w.table.params)
    if (models::isJkrLaw(p.law) && rMax > 0.0) w.reach = std::max(w.reach, -models::jkrBreakOverlap(models::JkrParams{p.gamma, p.eStar, rMax}));
  std::swap(w.pairs, w.oldPairs);
  std::swap(w.history, w.oldHistory);
  updateBroadPhase(w.spheres, w.bodies, w.skin, w.reach, w.settings.threads, w.pairs);
  transferHistory(w.oldPairs, w.oldHistory, w.pairs, w.history);
  std::swap(w.wallPairs, w.oldWallPairs);
  std::swap(w.wallHistory, w.oldWallHistory);
  updateWallCandidates(w.spheres, w.bodies, w.walls, w.skin, w.reach, w.settings.threads, w.wallPairs);
  transferWallHistory(w.oldWallPairs, w.oldWallHistory, w.wallPairs, w.wallHistory);
  // The old buffers are only needed during the transfer; free them (rebuilds are rare).
  w.oldPairs = PairList{};
  w.oldHistory.release();
  w.oldWallPairs = WallPairList{};
  w.oldWallHistory = std::vector<WallHistory>{};
  w.wallForces.force.resize(w.wallPairs.size());
  w.wallForces.torque.resize(w.wallPairs.size());
  w.wallForces.wallTorque.resize(w.wallPairs.size());
  w.positionAtBuild = w.spheres.position;
  w.liveValid = false;
  // Reach of wall rotations: farthest corner of the particle bounding box from any wall origin.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const auto& p : w.spheres.position) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  w.wallReachRadius = 0.0;
  for (auto& wall : w.walls) {
    wall.poseAtBuild = wall.state.pose;
    if (w.spheres.size() == 0) continue;
    for (int c = 0; c < 8; ++c) {
      const Vec3 corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
      w.wallReachRadius = std::max(w.wallReachRadius, (corner - wall.state.pose.translation()).norm() + w.skin);
    }
  }
  updateWallTriangles(w.positionAtBuild, w.spheres, w.walls, w.skin, w.reach, w.wallPairs);  // needs poseAtBuild
  w.needRebuild = false;
  ++w.times.rebuilds;
  w.times.broadPhase += since(t0);
}

/// moved2: the largest squared displacement since the rebuild if the caller has it (FusedDrift).
bool needsRebuild(WorldImpl& w, const double* moved2 = nullptr) {
  if (w.needRebuild) return true;
  const double half = 0.5 * w.skin;
  double maxD2 = moved2 ? *moved2 : 0.0;
  updateLiveSets(w);
  const std::size_t n = w.movingAll ? w.spheres.size() : w.movingSpheres.size();
  const int nt = std::max(1, w.settings.threads);
  // A max is exact in any order: the same answer for every thread count. Each thread reads the
  // spheres of its own pair range when the list is cut (PairList::sphereCut), the ones it has just
  // moved.
  auto moved = [&](std::size_t k) { return (w.spheres.position[k] - w.positionAtBuild[k]).squaredNorm(); };
  const auto& cut = w.pairs.sphereCut;
  const double* x = w.spheres.position.empty() ? nullptr : w.spheres.position.data()->data();
  const double* x0 = w.positionAtBuild.empty() ? nullptr : w.positionAtBuild.data()->data();
  if (moved2) {
    // taken as given
  } else if (w.movingAll && nt > 1 && n > 4096 && w.pairs.ownerRanges == nt && cut.size() == static_cast<std::size_t>(nt) + 1) {
#pragma omp parallel for schedule(static, 1) num_threads(nt) reduction(max : maxD2)
    for (int t = 0; t < nt; ++t)
      maxD2 = std::max(maxD2, largestMove2(x, x0, static_cast<std::size_t>(cut[static_cast<std::size_t>(t)]), static_cast<std::size_t>(cut[static_cast<std::size_t>(t) + 1])));
  } else if (w.movingAll && !(nt > 1 && n > 4096)) {
    maxD2 = x ? largestMove2(x, x0, 0, n) : 0.0;
  } else {
#pragma omp parallel for schedule(static) num_threads(nt) reduction(max : maxD2) if (nt > 1 && n > 4096)
    for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(n); ++kk)
      maxD2 = std::max(maxD2, moved(w.movingAll ? static_cast<std::size_t>(kk) : static_cast<std::size_t>(w.movingSpheres[static_cast<std::size_t>(kk)])));
  }
  const double ds = std::sqrt(maxD2);
  if (ds > half) return true;
  double dw = 0.0;
  for (const auto& wall : w.walls) {
    const double d = (wall.state.pose.translation() - wall.poseAtBuild.translation()).norm() +
                     rotationAngle(wall.state.pose.linear(), wall.poseAtBuild.linear()) * w.wallReachRadius;
    dw = std::max(dw, d);
  }
  return ds + dw > w.skin;
}

void updateWalls(WorldImpl& w, double t, double dt) {
  for (auto& wall : w.walls) {
    if (wall.servo) {
      advanceServo(wall, dt);
    } else if (wall.def.motion) {
      wall.state = wall.def.motion(t);
    }
    wall.refresh();
  }
}

double mechanicalEnergy(const World& world) { return world.energy().total(); }

/// Work done on the particles by the kinematic groups over one step (the particles' force on a
/// body is b.force, its torque about the centre of mass b.torque).
double kinematicWork(const WorldImpl& w, double dt) {
  double work = 0.0;
  for (const auto& g : w.kinematic)
    for (BodyIndex bi : g.bodies) {
      const auto k = static_cast<std::size_t>(bi);
      work -= (w.bodies.force[k].dot(w.bodies.velocity[k]) + w.bodies.torque[k].dot(w.bodies.angularVelocity[k])) * dt;
    }
  return work;
}

std::expected<void, StepError> checkState(const WorldImpl& w) {
  const BodyStore& b = w.bodies;
  const double vmax2 = w.settings.runawaySpeed * w.settings.runawaySpeed;
  std::vector<std::size_t> bad;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const double v2 = b.velocity[k].squaredNorm();
    const double x2 = b.position[k].squaredNorm();
    if (!(v2 <= vmax2) || !std::isfinite(x2) || !std::isfinite(b.angularMomentum[k].squaredNorm())) {
      bad.push_back(k);
      if (bad.size() >= 20) break;
    }
  }
  if (bad.empty()) return {};
  StepError e;
  std::string list;
  for (std::size_t k : bad) {
    ParticleDump d{static_cast<BodyIndex>(k), b.position[k], b.velocity[k], b.angularVelocity[k], b.force[k]};
    e.particles.push_back(d);
    list += fmt::format("\n  body {}: x = ({:.6g}, {:.6g}, {:.6g}) m, v = ({:.6g}, {:.6g}, {:.6g}) m/s, F = ({:.6g}, {:.6g}, {:.6g}) N", k,
                        d.position.x(), d.position.y(), d.position.z(), d.velocity.x(), d.velocity.y(), d.velocity.z(), d.force.x(),
                        d.force.y(), d.force.z());
  }
  e.message = fmt::format("step {} (t = {:.9g} s): {} body(ies) with NaN state or speed above {:g} m/s (time step too large or overlapping "
                          "initial particles?):{}",
                          w.stepCount, w.time, bad.size(), w.settings.runawaySpeed, list);
  return std::unexpected(e);
}

}  // namespace

std::expected<void, std::string> World::setTimeStep(double dt) {
  auto ok = checkDt(*mImpl, dt);
  if (!ok) return ok;
  mImpl->settings.timeStep = dt;
  return {};
}

namespace {

/// The bodies of the spheres that each thread's pair range owns (PairList::sphereCut), for the
/// integration to take the same split; null until a contact pass has cut the current list.
const std::int32_t* threadBodyCut(WorldImpl& w) {
  const int nt = w.settings.threads;
  const auto& cut = w.pairs.sphereCut;
  if (nt < 2 || w.pairs.ownerRanges != nt || cut.size() != static_cast<std::size_t>(nt) + 1) return nullptr;
  const auto ns = w.spheres.size();
  const auto nb = static_cast<std::int32_t>(w.bodies.size());
  w.bodyCut.resize(cut.size());
  for (std::size_t t = 0; t < cut.size(); ++t) {
    const auto c = static_cast<std::size_t>(cut[t]);
    w.bodyCut[t] = t == 0 ? 0 : c < ns && t + 1 < cut.size() ? w.spheres.body[c] : nb;
  }
  return w.bodyCut.data();
}

}  // namespace

std::expected<void, StepError> World::step() { return stepOnce(false); }

std::expected<void, StepError> World::stepOnce(bool deferKick) {
  WorldImpl& w = *mImpl;
  const double dt = w.settings.timeStep;
  if (w.tableDirty) w.rebuildTable();
  if (!w.dtChecked) {
    if (auto ok = checkDt(w, dt); !ok) return std::unexpected(StepError{ok.error(), {}});
    w.dtChecked = true;
  }
  if (!w.forcesValid) {
    w.shrink();
    updateSpheresFromBodies(w.bodies, w.spheres, w.settings.threads);
    if (needsRebuild(w)) rebuildNeighbours(w);
    const auto t0 = Clock::now();
    formBonds(w);
    computeContactForces(w);
    computeBondForces(w);
    accumulateBodyForces(w);
    w.times.contactForces += since(t0);
    w.forcesValid = true;
    // Energy baseline: what the system holds now plus what was already dissipated.
    w.energyInput = mechanicalEnergy(*this) + w.dissipatedCarry - w.wallWork;
  }

  auto t0 = Clock::now();
  const bool pending = std::exchange(w.kickPending, false);
  const bool drifted = std::exchange(w.drifted, false);
  const bool placed = drifted ? w.driftPlaced
                              : integrateFirstHalf(w.bodies, w.spheres, w.settings.gravity, dt, w.settings.threads, pending, w.settings.runawaySpeed,
                                                   w.largeBed(), threadBodyCut(w));
  moveKinematicBodies(w, w.time + dt);
  updateWalls(w, w.time + dt, dt);
  w.times.integrate += since(t0);

  if (needsRebuild(w, drifted ? &w.driftMoved2 : nullptr)) rebuildNeighbours(w);

  t0 = Clock::now();
  if (!w.bondTable.empty()) {
    formBonds(w);
  }
  // The next step's first half in the contact pass, where it can be (FusedDrift): a bed of lone
  // spheres on more than one thread, without bonds, drag or kinematic bodies.
  FusedDrift drift{w.settings.runawaySpeed};
  const bool fuse = deferKick && placed && w.settings.threads > 1 && w.bonds.empty() && w.kinematic.empty() && !w.settings.airDrag;
  computeContactForces(w, fuse ? &drift : nullptr);
  if (!w.bonds.empty()) computeBondForces(w);
  accumulateBodyForces(w);
  applyAirDrag(w);
  w.times.contactForces += since(t0);

  t0 = Clock::now();
  bool ok = true;
  if (drift.done) {
    w.drifted = true;
    w.driftPlaced = drift.placed;
    w.driftMoved2 = drift.maxMoved2;
  } else if (deferKick && placed) {
    w.kickPending = true;
  } else {
    ok = integrateSecondHalf(w.bodies, w.spheres, w.settings.gravity, dt, w.settings.threads, w.settings.runawaySpeed, threadBodyCut(w));
  }
  w.times.integrate += since(t0);
  w.time += dt;
  ++w.stepCount;
  if (!w.kinematic.empty()) w.wallWork += kinematicWork(w, dt);
  for (const auto& wall : w.walls) {
    // Work done by the wall on the particles: -(F_on_wall . v + T_on_wall . omega) dt.
    w.wallWork -= (wall.load.force.dot(wall.state.velocity) + wall.load.torque.dot(wall.state.angularVelocity)) * dt;
  }
  if (ok && placed) return {};
  return checkState(w);
}

std::expected<void, StepError> World::steps(std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k) {
    if (auto r = stepOnce(k + 1 < n); !r) return r;  // a failed step applies its own kick
  }
  return {};
}

std::expected<void, StepError> World::advance(double duration) {
  return steps(static_cast<std::int64_t>(std::llround(duration / mImpl->settings.timeStep)));
}

double World::time() const { return mImpl->time; }
double World::timeStep() const { return mImpl->settings.timeStep; }
std::int64_t World::stepCount() const { return mImpl->stepCount; }

WorldView World::view() const {
  const WorldImpl& w = *mImpl;
  WorldView v;
  v.time = w.time;
  v.spheres.position = w.spheres.position;
  v.spheres.radius = w.spheres.radius;
  v.spheres.body = w.spheres.body;
  v.spheres.material = w.spheres.material;
  v.bodies.position = w.bodies.position;
  v.bodies.orientation = w.bodies.orientation;
  v.bodies.velocity = w.bodies.velocity;
  v.bodies.angularVelocity = w.bodies.angularVelocity;
  v.bodies.mass = w.bodies.mass;
  v.bodies.fixed = w.bodies.fixed;
  w.wallViews.resize(w.walls.size());
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const WallData& wall = w.walls[k];
    w.wallViews[k] = WallView{wall.def.shape.get(), wall.state.pose, wall.def.material, wall.def.name, wall.def.visible};
  }
  v.walls = w.wallViews;
  return v;
}

WallLoad World::wallLoad(WallIndex wi) const { return mImpl->walls.at(static_cast<std::size_t>(wi)).load; }
WallState World::wallState(WallIndex wi) const { return mImpl->walls.at(static_cast<std::size_t>(wi)).state; }
std::size_t World::bodyCount() const { return mImpl->bodies.size(); }
std::size_t World::sphereCount() const { return mImpl->spheres.size(); }
BodyIndex World::sphereBody(SphereIndex s) const { return mImpl->spheres.body.at(static_cast<std::size_t>(s)); }
Vec3 World::bodyForce(BodyIndex b) const { return mImpl->bodies.force.at(static_cast<std::size_t>(b)); }
Vec3 World::bodyTorque(BodyIndex b) const { return mImpl->bodies.torque.at(static_cast<std::size_t>(b)); }
Vec3 World::bodyInertia(BodyIndex b) const { return mImpl->bodies.inertia.at(static_cast<std::size_t>(b)); }
Vec3 World::bodyAngularMomentum(BodyIndex b) const { return mImpl->bodies.angularMomentum.at(static_cast<std::size_t>(b)); }

Energy World::energy() const {
  const WorldImpl& w = *mImpl;
  Energy e;
  const BodyStore& b = w.bodies;
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (b.fixed[k]) continue;
    e.translational += 0.5 * b.mass[k] * b.velocity[k].squaredNorm();
    e.rotational += 0.5 * b.angularVelocity[k].dot(b.angularMomentum[k]);
    e.gravitational -= b.mass[k] * w.settings.gravity.dot(b.position[k]);
  }
  // Elastic energy from the current overlaps and springs (same kernels as the force pass).
  const SphereStore& s = w.spheres;
  if (!w.tableDirty) {
    for (std::size_t k = 0; k < w.pairs.size(); ++k) {
      if (!w.history.active(k)) continue;
      const models::ContactHistory h = w.history.get(k);
      const auto i = static_cast<std::size_t>(w.pairs.first[k]), j = static_cast<std::size_t>(w.pairs.second[k]);
      const double delta = s.radius[i] + s.radius[j] - (s.position[i] - s.position[j]).norm();
      if (delta <= 0.0) continue;
      const auto& p = w.table.at(s.material[i], s.material[j]);
      const double rStar = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
      const double sqrtRd = std::sqrt(rStar * delta);
      const double fnEl = models::HertzNormal::elasticForce(p.eStar, sqrtRd, delta);
      e.elastic += models::HertzNormal::energy(fnEl, delta) + 0.5 * 8.0 * p.gStar * sqrtRd * h.xi.squaredNorm();
      if (p.law == models::LawId::HertzEpsd) {
        const double kr = 2.25 * (fnEl / delta) * p.muR * p.muR * rStar * rStar;
        if (kr > 0.0) e.elastic += 0.5 * h.rolling.squaredNorm() / kr;
      }
    }
    const double mergeCos = std::cos(w.settings.mergeAngle * M_PI / 180.0);
    for (std::size_t k = 0; k < w.wallPairs.size(); ++k) {
      const auto si = static_cast<std::size_t>(w.wallPairs.sphere[k]);
      const WallData& wall = w.walls[static_cast<std::size_t>(w.wallPairs.wall[k])];
      WallFeature f[cMaxWallFeatures];
      const int nf = wallFeatures(wall, s.position[si], s.radius[si], 0.0, mergeCos, f);
      const auto& p = w.table.at(s.material[si], wall.def.material);
      for (int m = 0; m < nf; ++m) {
        const double delta = s.radius[si] - f[m].distance;
        if (delta <= 0.0) continue;
        const double sqrtRd = std::sqrt(s.radius[si] * delta);
        const double fnEl = models::HertzNormal::elasticForce(p.eStar, sqrtRd, delta);
        e.elastic += models::HertzNormal::energy(fnEl, delta);
        for (const auto& sl : w.wallHistory[k].slot)
          if (sl.feature == f[m].feature && sl.normal.dot(f[m].normal) > 0.99) { e.elastic += 0.5 * 8.0 * p.gStar * sqrtRd * sl.history.xi.squaredNorm(); break; }
      }
    }
  }
  for (const auto& m : w.merged) e.elastic += m.elasticEnergy;
  e.wallWork = w.wallWork;
  e.dissipated = w.energyInput + w.wallWork - e.total();
  return e;
}

const std::vector<ContactEvent>& World::contacts() const { return mImpl->events; }
std::size_t World::bondCount() const { return mImpl->bonds.size(); }
std::size_t World::brokenBondCount() const { return mImpl->brokenBonds; }
std::size_t World::activeContactCount() const { return mImpl->activeContacts; }
PhaseTimes World::phaseTimes() const { return mImpl->times; }

std::vector<double> World::threadShares() const {
  const WorldImpl& w = *mImpl;
  if (w.pairs.ownerRanges < 2) return {};
  if (w.balance.share.size() == static_cast<std::size_t>(w.pairs.ownerRanges)) return w.balance.share;
  return std::vector<double>(static_cast<std::size_t>(w.pairs.ownerRanges), 1.0 / w.pairs.ownerRanges);
}

std::size_t World::memoryBytes() const {
  const WorldImpl& w = *mImpl;
  auto cap = [](const auto& v) { return v.capacity() * sizeof(typename std::decay_t<decltype(v)>::value_type); };
  std::size_t m = 0;
  const SphereStore& s = w.spheres;
  m += cap(s.position) + cap(s.motion) + cap(s.simple) + cap(s.comOffset) + cap(s.radius) + cap(s.invMass) + cap(s.inertia) + cap(s.body) +
       cap(s.material) + cap(s.localOffset) + cap(s.force) + cap(s.torque);
  const BodyStore& b = w.bodies;
  m += cap(b.position) + cap(b.velocity) + cap(b.orientation) + cap(b.angularMomentum) + cap(b.angularVelocity) + cap(b.force) +
       cap(b.torque) + cap(b.mass) + cap(b.inertia) + cap(b.fixed) + cap(b.simple) + cap(b.firstSphere) + cap(b.sphereCount);
  for (const PairList* p : {&w.pairs, &w.oldPairs}) m += cap(p->first) + cap(p->second) + cap(p->rowStart) + cap(p->colStart) + cap(p->colPair);
  for (const PairHistory* h : {&w.history, &w.oldHistory}) m += cap(h->xi) + cap(h->rolling) + cap(h->state);
  for (const PairList* p : {&w.pairs, &w.oldPairs})
    m += cap(p->owner) + cap(p->sphereCut) + cap(p->pairCut) + cap(p->partialSlot) + cap(p->partialStart) + cap(p->partialSphere) +
         cap(p->partialApplyStart) + cap(p->partialApply) + cap(p->partialFirstPair) + cap(p->lentStart) + cap(p->lentSphere) +
         cap(p->keptStart) + cap(p->keptSphere) + cap(p->rangeWaits);
  for (const auto& v : w.boundary) m += cap(v);
  m += cap(w.partialForce) + cap(w.partialTorque);
  m += cap(w.wallPairs.sphere) + cap(w.wallPairs.wall) + cap(w.wallPairs.rowStart) + cap(w.oldWallPairs.sphere) + cap(w.oldWallPairs.wall) +
       cap(w.oldWallPairs.rowStart) + cap(w.wallHistory) + cap(w.oldWallHistory) + cap(w.wallForces.force) + cap(w.wallForces.torque) +
       cap(w.wallForces.wallTorque) + cap(w.wallCount) + cap(w.positionAtBuild) + cap(w.events) + cap(w.bondParams) + cap(w.bondOwner) + cap(w.merged);
  for (const auto& v : w.bondHeld) m += cap(v);
  w.bonds.forEachColumn([&](const auto& c) { m += cap(c); });
  return m;
}

}  // namespace dem
