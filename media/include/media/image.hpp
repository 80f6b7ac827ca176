#pragma once
/// RGBA8 images: the one pixel format that flows between the renderer, overlays, PNG and video.
/// Rows are stored top-down (row 0 is the top of the picture), 4 bytes per pixel, no padding.
#include <cstdint>
#include <vector>

namespace dem::media {

/// An 8-bit straight-alpha colour (unit: 0..255 per channel).
struct Rgba8 {
  std::uint8_t r = 0;  ///< red
  std::uint8_t g = 0;  ///< green
  std::uint8_t b = 0;  ///< blue
  std::uint8_t a = 255;  ///< alpha (255 = opaque)
  friend bool operator==(const Rgba8&, const Rgba8&) = default;
};

/// A floating-point colour used for drawing (unit: 0..1 per channel, straight alpha).
struct Color {
  double r = 0.0;  ///< red (0..1)
  double g = 0.0;  ///< green (0..1)
  double b = 0.0;  ///< blue (0..1)
  double a = 1.0;  ///< alpha (0..1, 1 = opaque)
};

/// An RGBA8 image, rows top-down, `rgba.size() == 4 * width * height`.
struct Image {
  int width = 0;                   ///< (unit: px)
  int height = 0;                  ///< (unit: px)
  std::vector<std::uint8_t> rgba;  ///< row-major, top row first, 4 bytes per pixel (R, G, B, A)

  /// An image of `w` x `h` pixels filled with `fill`; sizes below 0 are treated as 0.
  static Image filled(int w, int h, Rgba8 fill = {0, 0, 0, 255});
  /// True when the buffer size matches the dimensions and both dimensions are positive.
  bool valid() const;
  /// Pixel at column `x`, row `y` (row 0 at the top). No bounds check beyond a debug assert.
  Rgba8 at(int x, int y) const;
  /// Sets the pixel at column `x`, row `y`; ignored outside the image.
  void set(int x, int y, Rgba8 c);
  friend bool operator==(const Image&, const Image&) = default;
};

/// Converts a 0..1 colour to 8 bits per channel (rounded, clamped).
Rgba8 toRgba8(const Color& c);
/// Converts 8 bits per channel to a 0..1 colour.
Color toColor(Rgba8 c);

/// Flips the rows (bottom-up <-> top-down), e.g. for OpenGL read-backs.
void flipRows(Image& img);

}  // namespace dem::media
