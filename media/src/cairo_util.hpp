#pragma once
// cairo helpers shared by overlay.cpp, plot.cpp and compare.cpp (private to media/).
#include <cairo.h>

#include <string_view>

#include "media/overlay.hpp"

namespace dem::media::detail {

void setColor(cairo_t* cr, const Color& c);
void setLine(cairo_t* cr, const LineStyle& s);
void selectFont(cairo_t* cr, const TextStyle& s);
TextExtent measure(cairo_t* cr, std::string_view text, const TextStyle& s);
void drawText(cairo_t* cr, Point at, std::string_view text, const TextStyle& s);
void drawMarker(cairo_t* cr, Point at, MarkerShape shape, double size, Color fill, Color edge,
                double edgeWidth);
void roundedRect(cairo_t* cr, double x, double y, double w, double h, double r);

}  // namespace dem::media::detail
