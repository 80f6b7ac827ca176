#pragma once
/// The `seedlab` command line: subcommands rigs, run, runs, ... (CLI11).
namespace dem::cli {

/// Runs the command line; returns the process exit code
/// (0 ok, 1 run failed, 2 bad usage or input, 130 interrupted).
int runApp(int argc, char** argv);

}  // namespace dem::cli
