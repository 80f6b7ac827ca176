#include "media/image.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

namespace dem::media {

Image Image::filled(int w, int h, Rgba8 fill) {
  Image img;
  img.width = std::max(w, 0);
  img.height = std::max(h, 0);
  img.rgba.resize(4 * static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height));
  for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
    img.rgba[i] = fill.r;
    img.rgba[i + 1] = fill.g;
    img.rgba[i + 2] = fill.b;
    img.rgba[i + 3] = fill.a;
  }
  return img;
}

bool Image::valid() const {
  return width > 0 && height > 0 &&
         rgba.size() == 4 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
}

Rgba8 Image::at(int x, int y) const {
  assert(x >= 0 && y >= 0 && x < width && y < height);
  const std::size_t i = 4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(x));
  return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

void Image::set(int x, int y, Rgba8 c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = 4 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(x));
  rgba[i] = c.r;
  rgba[i + 1] = c.g;
  rgba[i + 2] = c.b;
  rgba[i + 3] = c.a;
}

namespace {
std::uint8_t to8(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}
}  // namespace

Rgba8 toRgba8(const Color& c) { return {to8(c.r), to8(c.g), to8(c.b), to8(c.a)}; }

Color toColor(Rgba8 c) { return {c.r / 255.0, c.g / 255.0, c.b / 255.0, c.a / 255.0}; }

void flipRows(Image& img) {
  const std::size_t stride = 4 * static_cast<std::size_t>(img.width);
  std::vector<std::uint8_t> tmp(stride);
  for (int y = 0; y < img.height / 2; ++y) {
    std::uint8_t* a = img.rgba.data() + static_cast<std::size_t>(y) * stride;
    std::uint8_t* b = img.rgba.data() + static_cast<std::size_t>(img.height - 1 - y) * stride;
    std::memcpy(tmp.data(), a, stride);
    std::memcpy(a, b, stride);
    std::memcpy(b, tmp.data(), stride);
  }
}

}  // namespace dem::media
