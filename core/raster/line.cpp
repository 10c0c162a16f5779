/// \file
/// Bresenham's line (J. E. Bresenham, "Algorithm for computer control of a digital plotter",
/// IBM Systems Journal, 1965) in closed form; see line.h for the formula. This file holds the
/// O(1) membership test; drawing is a template in line_impl.h.

#include "core/raster/line.h"

namespace shadelab::core {

bool line_contains(Pixel64 a, Pixel64 b, Connectivity conn, Pixel64 p) {
    using namespace line_detail;
    // The canvas size does not matter here; make_axes needs some.
    const Axes l = make_axes(a.x, a.y, b.x, b.y, 1, 1);
    const std::int64_t pm = l.x_major ? p.x : p.y;
    const std::int64_t pn = l.x_major ? p.y : p.x;
    const std::int64_t k = (pm - l.m0) * l.sm;
    if (k < 0 || k > l.steps) return false;
    const std::int64_t off = l.offset(k);
    if (pn == l.minor_at(off)) return true;
    // The 4-connected corner before a diagonal step into k: (major(k), minor(offset(k - 1))).
    if (conn == Connectivity::k4 && k > 0) {
        const std::int64_t prev = l.offset(k - 1);
        return prev != off && pn == l.minor_at(prev);
    }
    return false;
}

}  // namespace shadelab::core
