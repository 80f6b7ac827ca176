#pragma once
/// DropTower: see docs in rigs/src/drop_tower.cpp and ../shared/docs/rigs.md.
#include "rigs/rig.hpp"

namespace dem::rigs {

class DropTower final : public Rig {
 public:
  ParamSchema schema() const override;
  std::expected<RigResult, std::string> run(RunContext& ctx) override;
};

}  // namespace dem::rigs
