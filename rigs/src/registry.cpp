// The rig registry: an explicit list (no self-registering static objects), in display order.
#include "rigs/direct_shear_box.hpp"
#include "rigs/drop_tower.hpp"
#include "rigs/piling_box.hpp"
#include "rigs/ramp_45.hpp"
#include "rigs/rig.hpp"
#include "rigs/sphere_drop.hpp"
#include "rigs/tilting_box.hpp"

namespace dem::rigs {

const std::vector<RigInfo>& rigRegistry() {
  static const std::vector<RigInfo> registry = {
      {"drop_tower", "seed-soil restitution: a seed dropped from H1 on the soil box; camera-read e = sqrt(H2/H1)",
       [] { return std::make_unique<DropTower>(); }},
      {"tilting_box", "seed-soil static friction: soil box tilted until seeds slip; mu = tan(theta)",
       [] { return std::make_unique<TiltingBox>(); }},
      {"ramp_45", "seed-soil rolling friction: seed rolls down a 45 degree, 100 mm incline; ruler-read distance S",
       [] { return std::make_unique<Ramp45>(); }},
      {"direct_shear", "soil shear strength: ZJ direct shear box; load-cell shear stress, peak, Mohr-Coulomb c and phi",
       [] { return std::make_unique<DirectShearBox>(); }},
      {"piling_box", "seed-soil angle of repose: plate lifted, seeds flow onto soil; angle from the front photograph",
       [] { return std::make_unique<PilingBox>(); }},
      {"sphere_drop", "a single sphere dropped on a plane; restitution e = sqrt(H2/H1) (closed-form check)",
       [] { return std::make_unique<SphereDrop>(); }},
  };
  return registry;
}

const RigInfo* findRig(const std::string& name) {
  for (const auto& r : rigRegistry())
    if (r.name == name) return &r;
  return nullptr;
}

}  // namespace dem::rigs
