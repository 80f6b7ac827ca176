// The test programs' main: Catch2's session, then the scratch folders this process made in the
// system's temporary folder are removed (those named seedlab... and ending in this process's
// id: the tests name their per-process scratch that way), so that runs of the suite do not pile
// them up.
#define CATCH_CONFIG_RUNNER
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

int main(int argc, char* argv[]) {
  const int rc = Catch::Session().run(argc, argv);
  namespace fs = std::filesystem;
  const std::string pid = std::to_string(::getpid());
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("seedlab", 0) != 0 || name.size() <= pid.size() + 1) continue;
    const char sep = name[name.size() - pid.size() - 1];
    if (name.compare(name.size() - pid.size(), pid.size(), pid) == 0 && (sep == '-' || sep == '_')) fs::remove_all(e.path(), ec);
  }
  return rc;
}
