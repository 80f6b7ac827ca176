#pragma once
/// Where seedlab finds its data and keeps its run store.
#include <filesystem>
#include <string>

namespace dem::cli {

/// The data folder (data/ of the source tree, or $SEEDLAB_DATA).
std::filesystem::path dataDir();
/// The default run store: $SEEDLAB_STORE, else $HOME/.local/share/seedlab/runs.sqlite.
std::filesystem::path defaultStorePath();
/// "0.1.0 (commit 1a2b3c4d5e6f)".
std::string versionString();

}  // namespace dem::cli
