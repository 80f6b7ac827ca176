// The seedlab command line. Each subcommand validates everything it was given before it
// creates any file, so a bad invocation leaves nothing behind.
#include "cli/app.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/paths.hpp"

namespace dem::cli {

namespace {

std::atomic<bool> gStop{false};

extern "C" void onSignal(int sig) {
  if (gStop.exchange(true)) {
    std::signal(sig, SIG_DFL);  // a second Ctrl-C ends at once
    std::raise(sig);
  }
}

}  // namespace

const std::atomic<bool>& stopFlag() { return gStop; }

void installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int runApp(int argc, char** argv) {
  CLI::App app{"seedlab: a virtual laboratory for calibrating and validating DEM models of seeds and soil"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", "seedlab " + versionString());
  app.footer("Run 'seedlab COMMAND --help' for the options of a command.");

  registerCommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    // An input the command's own checks missed: a clear message and a failure code, not
    // std::terminate. Finished runs are already in the store; the one in progress reads as
    // interrupted.
    std::fprintf(stderr, "seedlab: error: %s\n", e.what());
    return 1;
  }
  if (app.get_subcommands().empty()) {
    std::cout << app.help();
    return 0;
  }
  return commandExitCode();
}

}  // namespace dem::cli
