// `seedlab sweep` and `seedlab demo` (registered by registerRigCommands).
#include <CLI/CLI.hpp>

#include "cli/commands.hpp"

namespace dem::cli {

void registerRigCommands(CLI::App&) {}

}  // namespace dem::cli
