#pragma once
/// \file
/// Test helpers shared by the raster tests: a recording sink (Skia's FakeBlitter idea) that also
/// checks the SpanSink contract, and the brute-force even-odd oracle.

#include <gtest/gtest.h>

#include <cstdint>
#include <span>
#include <tuple>
#include <vector>

#include "core/raster/parity_fill.h"
#include "core/raster/span_sink.h"

namespace shadelab::core::testing {

/// Records spans and checks the sink contract: clipped, x0 < x1, rows increasing, spans within a
/// row increasing and disjoint.
class RecordingSink : public SpanSink {
  public:
    RecordingSink(int width, int height) : width_(width), height_(height) {}
    void span(int y, int x0, int x1) override {
        EXPECT_GE(y, 0);
        EXPECT_LT(y, height_);
        EXPECT_GE(x0, 0);
        EXPECT_LT(x0, x1);
        EXPECT_LE(x1, width_);
        if (!spans.empty()) {
            const auto& [py, px0, px1] = spans.back();
            EXPECT_TRUE(y > py || (y == py && x0 >= px1)) << "span order at row " << y;
        }
        spans.emplace_back(y, x0, x1);
    }
    /// Per-pixel coverage count, row-major.
    [[nodiscard]] std::vector<int> coverage() const {
        std::vector<int> c(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
        for (const auto& [y, x0, x1] : spans)
            for (int x = x0; x < x1; ++x) ++c[static_cast<std::size_t>(y * width_ + x)];
        return c;
    }
    std::vector<std::tuple<int, int, int>> spans;

  private:
    int width_, height_;
};

/// Brute force, independent of the scan converter: the centre (px, py) is inside when an odd
/// number of edges cross its scanline at x <= px (the v1 API's rule: a pair (xl, xr) of sorted
/// crossings fills xl <= px < xr, which is the same as "odd count of crossings at or left of px").
inline bool even_odd_inside(std::span<const Contour> contours, double px, double py) {
    bool inside = false;
    for (const Contour& c : contours) {
        const std::size_t n = c.size();
        for (std::size_t k = 0; k < n; ++k) {
            glm::dvec2 a = c[k], b = c[(k + 1) % n];
            if (a.y == b.y) continue;
            if (a.y > b.y) std::swap(a, b);
            if (!(a.y <= py && py < b.y)) continue;
            const double x = a.x + (py - a.y) * (b.x - a.x) / (b.y - a.y);
            if (x <= px) inside = !inside;
        }
    }
    return inside;
}

/// The oracle's coverage of a width x height canvas (0 or 1 per pixel).
inline std::vector<int> oracle_coverage(std::span<const Contour> contours, int width, int height) {
    std::vector<int> c(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i)
            c[static_cast<std::size_t>(j * width + i)] =
                even_odd_inside(contours, i + 0.5, j + 0.5) ? 1 : 0;
    return c;
}

}  // namespace shadelab::core::testing
