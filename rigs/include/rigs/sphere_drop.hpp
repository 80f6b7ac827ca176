#pragma once
/// SphereDrop: the smallest complete rig. One sphere falls from a height onto a rigid plane
/// and bounces; a side camera samples its height at a set frame rate, the apex after the first
/// impact gives H2, and e = sqrt(H2/H1). Truth is the normal velocity ratio at the impact.
/// With Hertz-Mindlin damping and no clipping, both converge to the input restitution
/// (physics.md 1.2), which makes this rig the end-to-end check of the whole path: config ->
/// engine -> instrument -> render -> video -> run store.
#include "rigs/rig.hpp"

namespace dem::rigs {

class SphereDrop final : public Rig {
 public:
  ParamSchema schema() const override;
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
};

}  // namespace dem::rigs
