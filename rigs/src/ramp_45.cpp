// Ramp45 (placeholder until its rig lands: it runs nothing and says so).
#include "rigs/ramp_45.hpp"

#include "rigs/rig_common.hpp"

namespace dem::rigs {

ParamSchema Ramp45::schema() const { return rigBaseSchema(); }

std::expected<RigResult, std::string> Ramp45::run(RunContext&) {
  return std::unexpected(std::string("rig 'ramp_45' is not implemented yet"));
}

}  // namespace dem::rigs
