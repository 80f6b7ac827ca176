#pragma once
/// Subcommands of the seedlab command line. Each registers itself on the CLI11 app and sets the
/// exit code through setExitCode().
#include <atomic>

namespace CLI {
class App;
}

namespace dem::cli {

/// Adds every subcommand to the app.
void registerCommands(CLI::App& app);
/// Exit code set by the subcommand that ran.
int commandExitCode();
void setExitCode(int code);

/// The Ctrl-C / SIGTERM flag (set by the signal handler) and its installation.
const std::atomic<bool>& stopFlag();
void installSignalHandlers();

/// Exit codes.
constexpr int cExitOk = 0, cExitFailed = 1, cExitUsage = 2, cExitInterrupted = 130;

}  // namespace dem::cli

namespace dem::cli {
/// Subcommands of later issues (materials, verify, bench, doe, ...), in extra_commands.cpp.
void registerExtraCommands(CLI::App& app);
/// `seedlab sweep` and `seedlab demo`, in rig_commands.cpp.
void registerRigCommands(CLI::App& app);
/// `seedlab gallery`, in gallery.cpp.
void registerGalleryCommand(CLI::App& app);
/// `seedlab verify`, in verify_command.cpp.
void registerVerifyCommand(CLI::App& app);
/// `seedlab gap` (convert, baseline, diagnose, blindtest), in gap_command.cpp.
void registerGapCommand(CLI::App& app);
}  // namespace dem::cli
