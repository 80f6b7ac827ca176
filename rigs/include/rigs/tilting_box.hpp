#pragma once
/// TiltingBox: see docs in rigs/src/tilting_box.cpp and ../shared/docs/rigs.md.
#include "rigs/rig.hpp"

namespace dem::rigs {

class TiltingBox final : public Rig {
 public:
  ParamSchema schema() const override;
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
};

}  // namespace dem::rigs
