#include "rigs/resume.hpp"

#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "store/atomic_file.hpp"

namespace dem::rigs {

namespace fs = std::filesystem;

namespace {

std::optional<nlohmann::json> readJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

}  // namespace

std::expected<int, std::string> openResumeDir(const fs::path& dir, const nlohmann::json& stamp) {
  std::error_code ec;
  const fs::path stampFile = dir / "stamp.json";
  if (fs::exists(dir, ec)) {
    const auto old = readJson(stampFile);
    if (!old || *old != stamp) fs::remove_all(dir, ec);
    if (ec) return std::unexpected(fmt::format("cannot clear the resume folder '{}' of another run: {}", dir.string(), ec.message()));
  }
  fs::create_directories(dir, ec);
  if (ec) return std::unexpected(fmt::format("cannot create the resume folder '{}': {}", dir.string(), ec.message()));
  if (!fs::exists(stampFile, ec)) {
    if (auto ok = store::writeFileAtomic(stampFile, stamp.dump(2) + "\n"); !ok) return std::unexpected(ok.error());
  }
  return keptSubRuns(dir);
}

int keptSubRuns(const fs::path& dir) {
  std::error_code ec;
  int kept = 0;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".json" && e.path().filename() != "stamp.json") ++kept;
  return kept;
}

std::optional<nlohmann::json> ResumeCache::load(const std::string& name) const {
  if (!enabled()) return std::nullopt;
  return readJson(mDir / (name + ".json"));
}

std::expected<void, std::string> ResumeCache::save(const std::string& name, const nlohmann::json& record) const {
  if (!enabled()) return {};
  return store::writeFileAtomic(mDir / (name + ".json"), record.dump() + "\n");
}

std::expected<void, std::string> ResumeCache::keepFile(const fs::path& file) const {
  if (!enabled()) return {};
  std::error_code ec;
  // Copied under a temporary name and renamed, so that a kept file is always whole.
  const fs::path tmp = mDir / (file.filename().string() + ".part");
  fs::copy_file(file, tmp, fs::copy_options::overwrite_existing, ec);
  if (!ec) (void)store::syncFile(tmp);
  if (!ec) fs::rename(tmp, mDir / file.filename(), ec);
  if (ec) return std::unexpected(fmt::format("cannot keep '{}' in the resume folder '{}': {}", file.string(), mDir.string(), ec.message()));
  return {};
}

std::expected<void, std::string> ResumeCache::keepFiles(const std::vector<std::string>& names, const fs::path& dir) const {
  for (const auto& n : names)
    if (auto ok = keepFile(dir / n); !ok) return ok;
  return {};
}

bool ResumeCache::restoreFiles(const nlohmann::json& names, const fs::path& dir) const {
  if (!names.is_array()) return false;
  for (const auto& n : names)
    if (!n.is_string() || !restoreFile(n.get<std::string>(), dir / n.get<std::string>())) return false;
  return true;
}

bool ResumeCache::restoreFile(const std::string& fileName, const fs::path& dst) const {
  if (!enabled()) return false;
  std::error_code ec;
  const fs::path src = mDir / fileName;
  if (!fs::exists(src, ec)) return false;
  fs::copy_file(src, dst, fs::copy_options::overwrite_existing, ec);
  return !ec;
}

void ResumeCache::remove(const std::string& fileName) const {
  if (!enabled()) return;
  std::error_code ec;
  fs::remove(mDir / fileName, ec);
}

}  // namespace dem::rigs
