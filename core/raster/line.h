#pragma once
/// \file
/// Digital straight lines between pixels: the 8-connected Bresenham line and a 4-connected one,
/// clipped to a canvas without walking the off-canvas part (vertices may be 1e9 pixels away).

#include <cstdint>

#include "core/raster/connectivity.h"

namespace shadelab::core {

/// A pixel with 64-bit coordinates (a vertex far off the canvas).
struct Pixel64 {
    std::int64_t x = 0;
    std::int64_t y = 0;
    bool operator==(const Pixel64&) const = default;
};

/// Calls `plot(int x, int y)` for every pixel of the line from `a` to `b` (both ends included)
/// that lies on the width x height canvas, in order from a to b.
///
/// 8-connected: Bresenham's line. With n = max(|dx|, |dy|) steps along the major axis, step k
/// (0..n) is at major a + k·s and minor a + s'·floor((2k|d_minor| + n) / (2n)), the minor offset
/// k·|d_minor|/n rounded half up: exactly the pixels Bresenham's error accumulation picks, written
/// in closed form so the on-canvas range of k can be found directly (binary search on the
/// monotone minor coordinate) instead of stepping from a vertex far away.
/// 4-connected: the same line with the pixel (major k+1, minor k) inserted before every diagonal
/// step, so consecutive pixels share an edge (n + |d_minor| + 1 pixels).
/// Cost O(log n + pixels on the canvas). Preconditions: |coordinates| < 2^60.
template <class Plot>
void for_each_line_pixel(Pixel64 a, Pixel64 b, Connectivity conn, int width, int height,
                         Plot&& plot);

/// True when pixel p is on the line from a to b as for_each_line_pixel draws it. O(1).
bool line_contains(Pixel64 a, Pixel64 b, Connectivity conn, Pixel64 p);

}  // namespace shadelab::core

#include "core/raster/line_impl.h"
