#pragma once
/// Atomic file writes: a reader sees either the old file or the whole new one, never a torn one.
#include <expected>
#include <filesystem>
#include <string>

namespace dem::store {

/// Writes `text` to `path` atomically (temporary file in the same folder, fsync, rename).
std::expected<void, std::string> writeFileAtomic(const std::filesystem::path& path, const std::string& text);

}  // namespace dem::store
