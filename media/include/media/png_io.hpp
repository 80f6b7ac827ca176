#pragma once
/// PNG reading and writing through libpng (8-bit RGBA, top-down rows).
#include <expected>
#include <filesystem>
#include <string>

#include "media/image.hpp"

namespace dem::media {

/// Writes `img` as an 8-bit RGBA PNG. Fails (with a message naming the file) when the image is
/// not valid (see Image::valid) or the file cannot be written.
std::expected<void, std::string> writePng(const std::filesystem::path& path, const Image& img);

/// Reads any PNG libpng understands (grey, palette, 16-bit ...) converted to 8-bit RGBA.
/// Fails with a message naming the file when it is missing or not a PNG.
std::expected<Image, std::string> readPng(const std::filesystem::path& path);

}  // namespace dem::media
