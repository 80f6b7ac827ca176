// The rig registry: an explicit list (no self-registering static objects), in display order.
#include "rigs/rig.hpp"
#include "rigs/sphere_drop.hpp"

namespace dem::rigs {

const std::vector<RigInfo>& rigRegistry() {
  static const std::vector<RigInfo> registry = {
      {"sphere_drop", "a single sphere dropped on a plane; camera-read restitution e = sqrt(H2/H1)",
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
