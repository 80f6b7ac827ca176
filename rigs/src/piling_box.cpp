// PilingBox (placeholder until its rig lands: it runs nothing and says so).
#include "rigs/piling_box.hpp"

#include "rigs/rig_common.hpp"

namespace dem::rigs {

ParamSchema PilingBox::schema() const { return rigBaseSchema(); }

std::expected<RigResult, std::string> PilingBox::run(RunContext&) {
  return std::unexpected(std::string("rig 'piling_box' is not implemented yet"));
}

}  // namespace dem::rigs
