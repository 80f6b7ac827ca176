#pragma once
/// Ramp45: see docs in rigs/src/ramp_45.cpp and ../shared/docs/rigs.md.
#include "rigs/rig.hpp"

namespace dem::rigs {

class Ramp45 final : public Rig {
 public:
  ParamSchema schema() const override;
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
};

}  // namespace dem::rigs
