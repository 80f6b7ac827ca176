#pragma once
/// The DEM world: particles (spheres and multi-sphere clumps), walls, materials, and the step.
#include <cstdint>
#include <expected>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dem/clump_template.hpp"
#include "dem/events.hpp"
#include "dem/material.hpp"
#include "dem/settings.hpp"
#include "dem/types.hpp"
#include "dem/wall.hpp"
#include "dem/world_view.hpp"

namespace dem {

struct WorldImpl;  // engine/src/world_impl.hpp

/// Timing of the step phases, accumulated since construction (unit: s of wall-clock time).
struct PhaseTimes {
  double broadPhase = 0.0;     ///< neighbour list rebuilds (cell grid)
  double narrowPhase = 0.0;    ///< wall contact geometry
  double contactForces = 0.0;  ///< contact laws and force gathering
  double integrate = 0.0;      ///< velocity Verlet and clump rotation
  std::int64_t rebuilds = 0;   ///< number of neighbour list rebuilds
};

/// A DEM simulation. Not copyable; movable.
class World {
 public:
  explicit World(const WorldSettings& s = {});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const WorldSettings& settings() const;

  /// Adds a material; returns its id. Throws std::invalid_argument for out-of-range values.
  MaterialId addMaterial(const Material& m);
  /// Sets the interaction of the pair (a, b), symmetric. Unset pairs use InteractionParams{}.
  void setInteraction(MaterialId a, MaterialId b, const InteractionParams& p);
  const Material& material(MaterialId m) const;
  std::size_t materialCount() const;

  /// Adds a lone sphere (centre m, radius m, velocity m/s). Returns its body index.
  BodyIndex addSphere(const Vec3& centre, double radius, MaterialId m, const Vec3& velocity = Vec3::Zero(),
                      bool fixed = false);
  /// Adds a rigid clump. `pose` places the TEMPLATE frame in the world; the engine stores the body
  /// in its principal frame (computeMassProperties / toPrincipalFrame). velocity (m/s) is that of
  /// the centre of mass, angularVelocity (rad/s) world frame.
  BodyIndex addClump(const ClumpTemplate& t, MaterialId m, const Pose& pose, const Vec3& velocity = Vec3::Zero(),
                     const Vec3& angularVelocity = Vec3::Zero(), bool fixed = false);
  /// Adds a clump whose mass properties are already known (e.g. cached by the caller for many
  /// copies of one template). `mp` must be computeMassProperties(t, density).
  BodyIndex addClump(const ClumpTemplate& t, const MassProperties& mp, MaterialId m, const Pose& pose,
                     const Vec3& velocity = Vec3::Zero(), const Vec3& angularVelocity = Vec3::Zero(),
                     bool fixed = false);

  /// Adds a wall. Throws std::invalid_argument for an unsupported or missing shape.
  WallIndex addWall(WallDef def);
  /// Prescribes a wall's motion (empty function = fixed at its current pose).
  void setWallMotion(WallIndex w, std::function<WallState(double)> motion);
  /// Moves fixed bodies as one rigid kinematic group that follows `motion` (a frozen particle bed
  /// carried by a moving apparatus, e.g. the tilting box): each body keeps its pose relative to
  /// motion(now) and at every step takes pose = motion(t).pose * local, velocity = motion.velocity
  /// + omega x (x - motion.pose.translation()) and angular velocity omega, so contacts see the
  /// moving surface exactly. The work the group does on the particles is booked like wall work.
  /// Throws std::invalid_argument for a body that is out of range or not fixed. Like wall
  /// motions, groups are not saved in checkpoints: register them again after loading.
  void addKinematicGroup(const std::vector<BodyIndex>& bodies, std::function<WallState(double)> motion);
  /// Puts a wall under servo control (replaces any prescribed motion).
  void setWallServo(WallIndex w, const ServoSettings& s);
  std::size_t wallCount() const;

  void setBodyFixed(BodyIndex b, bool fixed);
  /// Sets velocity (m/s) of the centre of mass and angular velocity (rad/s, world frame).
  void setBodyVelocity(BodyIndex b, const Vec3& v, const Vec3& omega);
  /// Moves a body (teleport); contact history of its spheres is kept.
  void setBodyPose(BodyIndex b, const Vec3& centreOfMass, const Quat& orientation);
  /// Removes nothing; marks bodies outside the box (min, max corners, m) as fixed. Returns how many.
  std::size_t freezeOutside(const Vec3& lo, const Vec3& hi);
  /// Renumbers the bodies (and their spheres with them) in the order of cells of the largest
  /// sphere diameter, the bed's longest axis slowest and its shortest fastest; bodies of one cell
  /// keep their order. The particles and the physics do not change, only the storage order and
  /// so the order of the sums. The threads' ranges of the contact pass are contiguous in this
  /// order, so they meet across the bed's smallest section, and fewer spheres lie on the cut
  /// (the same idea as LAMMPS's atom sorting). Returns the new index of each old body index;
  /// kinematic groups are renumbered. Throws std::logic_error once the world has stepped.
  std::vector<BodyIndex> sortBodies();

  /// One time step (velocity Verlet). On NaN or runaway speed it returns a StepError with a dump of the
  /// offending bodies (the state is that after the failed step); a time step above the stable
  /// fraction of the Rayleigh step is refused before anything moves.
  std::expected<void, StepError> step();
  /// n steps, to the same bits as n calls of step(), but faster: each step's second half kick is
  /// applied with the next step's first half, in one pass over the bodies. A runaway found in
  /// such a fused kick is reported at the end of the next step, if it still holds then.
  std::expected<void, StepError> steps(std::int64_t n);
  /// Steps until time() has grown by `duration` (s), rounded to whole steps (steps()).
  std::expected<void, StepError> advance(double duration);

  double time() const;            ///< (unit: s)
  double timeStep() const;        ///< (unit: s)
  /// Changes dt (s); refused (error message) above the stable fraction of the Rayleigh step.
  std::expected<void, std::string> setTimeStep(double dt);
  /// The Rayleigh step of the current particles (smallest element radius) (unit: s); 0 if empty.
  double rayleighStep() const;
  std::int64_t stepCount() const;

  /// Read-only snapshot (spans valid until the next step or add*).
  WorldView view() const;
  /// Force/torque of the particles on wall w during the last step.
  WallLoad wallLoad(WallIndex w) const;
  WallState wallState(WallIndex w) const;

  std::size_t bodyCount() const;
  std::size_t sphereCount() const;
  /// Body of the given element sphere.
  BodyIndex sphereBody(SphereIndex s) const;
  /// Force (N) and torque about the centre of mass (N m) on body b in the last step (gravity excluded).
  Vec3 bodyForce(BodyIndex b) const;
  Vec3 bodyTorque(BodyIndex b) const;
  /// Principal moments of inertia of body b (unit: kg m^2).
  Vec3 bodyInertia(BodyIndex b) const;
  /// Angular momentum of body b about its centre of mass, world frame (unit: kg m^2/s).
  Vec3 bodyAngularMomentum(BodyIndex b) const;

  Energy energy() const;
  /// Active contacts of the last step (filled only with WorldSettings::recordContacts).
  const std::vector<ContactEvent>& contacts() const;
  /// Bonds formed so far (intact or broken) and how many of them broke.
  std::size_t bondCount() const;
  std::size_t brokenBondCount() const;
  /// Number of active particle-particle and particle-wall contacts in the last step.
  std::size_t activeContactCount() const;
  PhaseTimes phaseTimes() const;
  /// The threads' current shares of the contact pass's modelled work (WorldSettings::threadShares,
  /// as corrected from their busy times); empty while the pass has not been cut into ranges.
  std::vector<double> threadShares() const;
  /// Approximate heap memory of the engine state (unit: bytes).
  std::size_t memoryBytes() const;

  /// Exact binary checkpoint of the whole state (particles, contact history, walls' poses,
  /// time). Motion functions are not saved; re-supply them with setWallMotion after load.
  std::expected<void, std::string> saveCheckpoint(const std::string& path) const;
  /// Loads a checkpoint written by saveCheckpoint into a world built with the same materials,
  /// interactions and walls (in the same order). Errors name the file and the mismatch.
  std::expected<void, std::string> loadCheckpoint(const std::string& path);

  /// Writes particles (velocity, force, clump id, radius) as a VTU file for ParaView.
  std::expected<void, std::string> writeParticlesVtu(const std::string& path) const;
  /// Writes the walls (triangulated at their current pose) as a VTU file.
  std::expected<void, std::string> writeWallsVtu(const std::string& path) const;

 private:
  /// One step; deferKick leaves its second half kick to the next step's first half (steps()).
  std::expected<void, StepError> stepOnce(bool deferKick);
  void noteChange();
  std::unique_ptr<WorldImpl> mImpl;
};

}  // namespace dem
