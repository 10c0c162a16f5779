#pragma once
/// \file
/// Seed fill ("контроль связности") of one projected face, for `fill: "seed"` renders: the face's
/// outline is rasterized into a mask, and the interior is repainted from seed pixels through
/// 4- or 8-neighbours, stopping at the outline. The outline is drawn so that the fill's
/// connectivity cannot leak through it (8-connected Bresenham lines for a 4-connected fill,
/// 4-connected lines for an 8-connected fill), and the face covers the outline pixels too.
///
/// Seeds: every pixel whose centre is inside the face by the parity rule and that no earlier seed
/// reached (so each interior region of a concave or self-intersecting face gets one). The face is
/// first clipped to a rectangle one pixel outside the canvas so the outline stays closed and
/// small; a region that reaches the mask's border (a sliver whose parity pixels fall outside the
/// rasterized outline) is outside the outline and is dropped, keeping its parity pixels.

#include <vector>

#include "core/raster/parity_fill.h"

namespace shadelab::core {

/// A run of covered pixels [x0, x1) on row y.
struct RowSpan {
    int y = 0;
    int x0 = 0;
    int x1 = 0;
};

/// Appends to `out` the pixels of a width x height canvas that a seed fill of the polygon
/// `outline` (pixel coordinates, y down) covers, as spans sorted by row then x, clipped to the
/// canvas. `connectivity` is 4 or 8.
void seed_fill_face(const Contour& outline, int width, int height, int connectivity,
                    std::vector<RowSpan>& out);

}  // namespace shadelab::core
