#pragma once
/// DirectShearBox: see docs in rigs/src/direct_shear_box.cpp and ../shared/docs/rigs.md.
#include "rigs/rig.hpp"

namespace dem::rigs {

class DirectShearBox final : public Rig {
 public:
  ParamSchema schema() const override;
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
};

}  // namespace dem::rigs
