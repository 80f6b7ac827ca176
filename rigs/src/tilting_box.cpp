// TiltingBox (placeholder until its rig lands: it runs nothing and says so).
#include "rigs/tilting_box.hpp"

#include "rigs/rig_common.hpp"

namespace dem::rigs {

ParamSchema TiltingBox::schema() const { return rigBaseSchema(); }

std::expected<RigResult, std::string> TiltingBox::run(RunContext&) {
  return std::unexpected(std::string("rig 'tilting_box' is not implemented yet"));
}

}  // namespace dem::rigs
