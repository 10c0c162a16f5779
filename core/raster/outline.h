#pragma once
/// \file
/// Polygon outlines as pixels, for seed fills: every edge of every contour drawn as a digital
/// line between its vertex pixels (floor(x), floor(y)), and the interior seed the service picks
/// for a shape without one.

#include <glm/vec2.hpp>
#include <optional>
#include <span>

#include "core/image/image.h"
#include "core/raster/connectivity.h"
#include "core/raster/line.h"
#include "core/raster/parity_fill.h"
#include "core/raster/region_mask.h"

namespace shadelab::core {

/// The pixel of a vertex: (floor(x), floor(y)), clamped to +-2^50 (non-finite gives 0).
Pixel64 vertex_pixel(glm::dvec2 v) noexcept;

/// Calls plot(x, y) for every on-canvas pixel of the outline of `contours` (each edge k -> k+1,
/// the last vertex joined to the first) drawn with `conn` lines. A pixel may be plotted more
/// than once (at shared vertices, crossing edges).
template <class Plot>
void for_each_outline_pixel(std::span<const Contour> contours, Connectivity conn, int width,
                            int height, Plot&& plot) {
    for (const Contour& c : contours) {
        const std::size_t n = c.size();
        for (std::size_t k = 0; k < n; ++k)
            for_each_line_pixel(vertex_pixel(c[k]), vertex_pixel(c[(k + 1) % n]), conn, width,
                                height, plot);
    }
}

/// True when pixel p is on the outline as for_each_outline_pixel draws it. O(vertices).
bool outline_contains(std::span<const Contour> contours, Connectivity conn, Pixel64 p);

/// A width x height mask, open everywhere except the outline (blocked).
RegionMask outline_region(std::span<const Contour> contours, Connectivity conn, int width,
                          int height);

/// Draws the outline in `color` on `image`.
void draw_outline(std::span<const Contour> contours, Connectivity conn, Rgb8 color, Image8& image);

/// The seed the service picks for a shape given without one: a pixel open in `mask` (not on
/// the outline) whose centre is inside, by the parity rule, both the polygon and the polygon the
/// outline traces (through the vertex pixels' centres). Among those, the middle of the longest
/// horizontal run of such pixels (the first one, top to bottom, left to right, on a tie), so the
/// seed sits in the thick of the shape rather than in a corner pocket the outline cuts off.
/// nullopt when there is none (a shape thinner than its outline): the caller then fills nothing.
/// Cost: two parity fills.
std::optional<glm::ivec2> interior_seed(std::span<const Contour> contours, const RegionMask& mask);

}  // namespace shadelab::core
