#pragma once
/// Atomic file writes: a reader sees either the old file or the whole new one, never a torn one.
#include <expected>
#include <filesystem>
#include <string>

namespace dem::store {

/// Writes `text` to `path` atomically (temporary file in the same folder, fsync, rename).
std::expected<void, std::string> writeFileAtomic(const std::filesystem::path& path, const std::string& text);

/// fsync of a file, or of a folder (its entries: renames into it). The error names the path; a
/// folder whose file system refuses fsync (EINVAL) counts as synced.
std::expected<void, std::string> syncFile(const std::filesystem::path& path);

}  // namespace dem::store
