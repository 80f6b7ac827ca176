#pragma once
/// JPEG reading and writing (lab photographs) through FFmpeg's MJPEG codec, and a reader that
/// accepts PNG or JPEG by content.
#include <expected>
#include <filesystem>
#include <string>

#include "media/image.hpp"

namespace dem::media {

/// Reads a baseline or progressive JPEG (any chroma subsampling) into RGBA8 (alpha 255).
/// Fails with a message naming the file.
std::expected<Image, std::string> readJpeg(const std::filesystem::path& path);

/// Writes `img` (alpha ignored) as a JPEG of quality `quality` (1 = worst .. 100 = best).
std::expected<void, std::string> writeJpeg(const std::filesystem::path& path, const Image& img,
                                           int quality = 92);

/// Reads a PNG or a JPEG, chosen by the file's first bytes (not its name).
std::expected<Image, std::string> readImage(const std::filesystem::path& path);

}  // namespace dem::media
