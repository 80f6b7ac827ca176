#pragma once
/// Colour maps for scalar fields (renderer colouring, plots) and a categorical palette.
#include <cstddef>

#include "media/image.hpp"

namespace dem::media {

/// A continuous colour map.
enum class Colormap {
  Viridis,   ///< perceptually uniform, dark blue -> yellow (matplotlib's viridis)
  Turbo,     ///< rainbow-like, high contrast (Google's turbo)
  CoolWarm,  ///< diverging blue -> white -> red (Moreland)
  Grey,      ///< black -> white
};

/// Colour of `t` in [0, 1] (clamped; NaN gives mid grey) under map `map`.
Color colormap(Colormap map, double t);

/// The i-th colour of a categorical palette (the 10 Tableau colours, then hue-spaced ones),
/// used for "colour per body" and plot series.
Color categoricalColor(std::size_t i);

}  // namespace dem::media
