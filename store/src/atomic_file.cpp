#include "store/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace dem::store {

namespace {

std::atomic<unsigned long> gTmpCounter{0};

}  // namespace

std::expected<void, std::string> writeFileAtomic(const std::filesystem::path& path, const std::string& text) {
  // A name of its own per call (process and counter), so that two threads writing one file never
  // share a temporary.
  auto tmp = path;
  tmp += fmt::format(".tmp-{}-{}", ::getpid(), gTmpCounter.fetch_add(1));
  auto failed = [&](const std::string& what) {
    const std::string msg = fmt::format("{}: {}: {}", tmp.string(), what, std::strerror(errno));
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return std::unexpected(msg);
  };
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return std::unexpected(fmt::format("{}: cannot write: {}", tmp.string(), std::strerror(errno)));
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    auto n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      auto e = failed("write failed");
      ::close(fd);
      return e;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // The data reach the disk before the name does: a crash leaves the old file or the new one.
  if (::fsync(fd) != 0) {
    auto e = failed("fsync failed");
    ::close(fd);
    return e;
  }
  if (::close(fd) != 0) return failed("close failed");
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return std::unexpected(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
  }
  // And the rename itself: sync the folder that holds the name (best effort).
  (void)syncFile(path.has_parent_path() ? path.parent_path() : std::filesystem::path("."));
  return {};
}

std::expected<void, std::string> syncFile(const std::filesystem::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::unexpected(fmt::format("{}: cannot open to sync: {}", path.string(), std::strerror(errno)));
  const bool ok = ::fsync(fd) == 0 || errno == EINVAL;
  const int err = errno;
  ::close(fd);
  if (!ok) return std::unexpected(fmt::format("{}: fsync failed: {}", path.string(), std::strerror(err)));
  return {};
}

}  // namespace dem::store
