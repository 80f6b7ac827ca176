// PNG through libpng's simplified API (png_image, libpng >= 1.6): it handles every colour type
// and bit depth on read and converts to RGBA8, which is all the lab needs.
#include "media/png_io.hpp"

#include <png.h>

#include <cstring>

namespace dem::media {

std::expected<void, std::string> writePng(const std::filesystem::path& path, const Image& img) {
  if (!img.valid()) {
    return std::unexpected("writePng(" + path.string() + "): invalid image " +
                           std::to_string(img.width) + "x" + std::to_string(img.height) +
                           " with " + std::to_string(img.rgba.size()) +
                           " bytes (need width, height > 0 and 4*width*height bytes)");
  }
  png_image pi;
  std::memset(&pi, 0, sizeof(pi));
  pi.version = PNG_IMAGE_VERSION;
  pi.width = static_cast<png_uint_32>(img.width);
  pi.height = static_cast<png_uint_32>(img.height);
  pi.format = PNG_FORMAT_RGBA;
  if (!png_image_write_to_file(&pi, path.string().c_str(), 0, img.rgba.data(), 0, nullptr)) {
    std::string msg = "writePng(" + path.string() + "): " + pi.message;
    png_image_free(&pi);
    return std::unexpected(msg);
  }
  return {};
}

std::expected<Image, std::string> readPng(const std::filesystem::path& path) {
  png_image pi;
  std::memset(&pi, 0, sizeof(pi));
  pi.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&pi, path.string().c_str())) {
    std::string msg = "readPng(" + path.string() + "): " + pi.message;
    png_image_free(&pi);
    return std::unexpected(msg);
  }
  pi.format = PNG_FORMAT_RGBA;
  Image img;
  img.width = static_cast<int>(pi.width);
  img.height = static_cast<int>(pi.height);
  img.rgba.resize(PNG_IMAGE_SIZE(pi));
  if (!png_image_finish_read(&pi, nullptr, img.rgba.data(), 0, nullptr)) {
    std::string msg = "readPng(" + path.string() + "): " + pi.message;
    png_image_free(&pi);
    return std::unexpected(msg);
  }
  return img;
}

}  // namespace dem::media
