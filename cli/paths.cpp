#include "cli/paths.hpp"

#include <cstdlib>

#include <fmt/format.h>

namespace dem::version {
extern const char* const cVersion;
extern const char* const cCommit;
}  // namespace dem::version

namespace dem::cli {

std::filesystem::path dataDir() {
  if (const char* env = std::getenv("SEEDLAB_DATA"); env && *env) return env;
  return SEEDLAB_DEFAULT_DATA_DIR;
}

std::filesystem::path defaultStorePath() {
  if (const char* env = std::getenv("SEEDLAB_STORE"); env && *env) return env;
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".local/share/seedlab/runs.sqlite";
  return "seedlab-runs.sqlite";
}

std::string versionString() { return fmt::format("{} (commit {})", version::cVersion, version::cCommit); }

}  // namespace dem::cli
