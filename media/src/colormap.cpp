// Colour maps as piecewise-linear interpolation between published control points
// (viridis and turbo sampled at 9 points from matplotlib / Google's tables; cool-warm from
// Moreland 2009). Nine points are enough for rendering and plotting at 8 bits.
#include "media/colormap.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace dem::media {

namespace {
using Stops = std::array<std::array<double, 3>, 9>;

constexpr Stops cViridis{{{0.267004, 0.004874, 0.329415},
                          {0.277018, 0.185228, 0.489898},
                          {0.229739, 0.322361, 0.545706},
                          {0.172719, 0.448791, 0.557885},
                          {0.127568, 0.566949, 0.550556},
                          {0.157851, 0.683765, 0.501686},
                          {0.369214, 0.788888, 0.382914},
                          {0.678489, 0.863742, 0.189503},
                          {0.993248, 0.906157, 0.143936}}};
constexpr Stops cTurbo{{{0.18995, 0.07176, 0.23217},
                        {0.25107, 0.37408, 0.84846},
                        {0.15844, 0.66325, 0.97661},
                        {0.10477, 0.89569, 0.72271},
                        {0.49321, 0.99359, 0.30936},
                        {0.83805, 0.90156, 0.20732},
                        {0.99212, 0.63951, 0.16014},
                        {0.88838, 0.31306, 0.05484},
                        {0.47960, 0.01583, 0.01055}}};
constexpr Stops cCoolWarm{{{0.230, 0.299, 0.754},
                           {0.375, 0.498, 0.880},
                           {0.554, 0.690, 0.996},
                           {0.722, 0.812, 0.954},
                           {0.865, 0.865, 0.865},
                           {0.957, 0.763, 0.671},
                           {0.958, 0.604, 0.482},
                           {0.885, 0.394, 0.310},
                           {0.706, 0.016, 0.150}}};

Color interpolate(const Stops& s, double t) {
  const double x = t * 8.0;
  const int i = std::min(7, static_cast<int>(x));
  const double f = x - i;
  const auto& a = s[static_cast<std::size_t>(i)];
  const auto& b = s[static_cast<std::size_t>(i) + 1];
  return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]), 1.0};
}

// HSV (h in [0,1)) to RGB, full value.
Color hsv(double h, double s, double v) {
  const double hh = (h - std::floor(h)) * 6.0;
  const int i = static_cast<int>(hh) % 6;
  const double f = hh - std::floor(hh);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p, 1};
    case 1: return {q, v, p, 1};
    case 2: return {p, v, t, 1};
    case 3: return {p, q, v, 1};
    case 4: return {t, p, v, 1};
    default: return {v, p, q, 1};
  }
}
}  // namespace

Color colormap(Colormap map, double t) {
  if (std::isnan(t)) return {0.5, 0.5, 0.5, 1.0};
  t = std::clamp(t, 0.0, 1.0);
  switch (map) {
    case Colormap::Viridis: return interpolate(cViridis, t);
    case Colormap::Turbo: return interpolate(cTurbo, t);
    case Colormap::CoolWarm: return interpolate(cCoolWarm, t);
    case Colormap::Grey: return {t, t, t, 1.0};
  }
  return {t, t, t, 1.0};
}

Color categoricalColor(std::size_t i) {
  static constexpr std::array<std::array<double, 3>, 10> cTableau{{{0.122, 0.467, 0.706},
                                                                   {1.000, 0.498, 0.055},
                                                                   {0.173, 0.627, 0.173},
                                                                   {0.839, 0.153, 0.157},
                                                                   {0.580, 0.404, 0.741},
                                                                   {0.549, 0.337, 0.294},
                                                                   {0.890, 0.467, 0.761},
                                                                   {0.498, 0.498, 0.498},
                                                                   {0.737, 0.741, 0.133},
                                                                   {0.090, 0.745, 0.812}}};
  if (i < cTableau.size()) return {cTableau[i][0], cTableau[i][1], cTableau[i][2], 1.0};
  // Golden-ratio hue steps give well-separated colours for any number of bodies.
  const double h = std::fmod(0.13 + 0.6180339887498949 * static_cast<double>(i), 1.0);
  const double s = 0.55 + 0.35 * static_cast<double>((i / 7) % 2);
  const double v = 0.80 + 0.15 * static_cast<double>((i / 3) % 2);
  return hsv(h, s, v);
}

}  // namespace dem::media
