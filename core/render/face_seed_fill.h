#pragma once
/// \file
/// Seed fill ("контроль связности") of one projected face, for `fill: "seed"` renders, built on
/// core/raster's outline lines and seed fill: the face's outline is rasterized into a mask over
/// its bounding box (8-connected Bresenham lines for a 4-connected fill, 4-connected lines for an
/// 8-connected fill, so the fill cannot leak through), and the interior is repainted from seed
/// pixels through 4- or 8-neighbours, stopping at the outline. The face covers its outline
/// pixels too.
///
/// Seeds: every pixel whose centre is inside the face by the parity rule and that no earlier seed
/// reached, so each interior region of a concave or self-intersecting face gets one. The mask is
/// the bounding box of the outline and parity pixels plus a ring of one pixel (where the canvas
/// allows); a fill that reaches the ring started outside the rasterized outline (a sliver whose
/// parity pixels the outline does not enclose) and is dropped, keeping its parity pixels. So a
/// seed-filled face is its parity-filled pixels plus its outline plus any pixels the outline
/// encloses that the parity rule left out: never less than the parity face, at most about one
/// outline's width more.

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
