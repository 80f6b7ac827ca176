// DropTower (placeholder until its rig lands: it runs nothing and says so).
#include "rigs/drop_tower.hpp"

#include "rigs/rig_common.hpp"

namespace dem::rigs {

ParamSchema DropTower::schema() const { return rigBaseSchema(); }

std::expected<RigResult, std::string> DropTower::run(RunContext&) {
  return std::unexpected(std::string("rig 'drop_tower' is not implemented yet"));
}

}  // namespace dem::rigs
