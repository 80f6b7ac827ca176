#include <CLI/CLI.hpp>

#include "cli/commands.hpp"

namespace dem::cli {

void registerExtraCommands(CLI::App&) {}

}  // namespace dem::cli
