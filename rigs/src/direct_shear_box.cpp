// DirectShearBox (placeholder until its rig lands: it runs nothing and says so).
#include "rigs/direct_shear_box.hpp"

#include "rigs/rig_common.hpp"

namespace dem::rigs {

ParamSchema DirectShearBox::schema() const { return rigBaseSchema(); }

std::expected<RigResult, std::string> DirectShearBox::run(RunContext&) {
  return std::unexpected(std::string("rig 'direct_shear' is not implemented yet"));
}

}  // namespace dem::rigs
