#include "core/raster/line.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <set>
#include <vector>

namespace shadelab::core {
namespace {

using Pixels = std::vector<std::pair<std::int64_t, std::int64_t>>;

/// Textbook incremental Bresenham (integer error term), all octants, ties stepping the minor
/// axis (error >= 0), with no clipping.
Pixels bresenham_reference(Pixel64 a, Pixel64 b) {
    Pixels out;
    const std::int64_t dx = std::llabs(b.x - a.x), dy = std::llabs(b.y - a.y);
    const int sx = b.x < a.x ? -1 : 1, sy = b.y < a.y ? -1 : 1;
    std::int64_t x = a.x, y = a.y;
    if (dx >= dy) {
        std::int64_t err = 2 * dy - dx;
        for (std::int64_t k = 0; k <= dx; ++k) {
            out.emplace_back(x, y);
            if (err >= 0 && dx > 0) {
                y += sy;
                err -= 2 * dx;
            }
            err += 2 * dy;
            x += sx;
        }
    } else {
        std::int64_t err = 2 * dx - dy;
        for (std::int64_t k = 0; k <= dy; ++k) {
            out.emplace_back(x, y);
            if (err >= 0) {
                x += sx;
                err -= 2 * dy;
            }
            err += 2 * dx;
            y += sy;
        }
    }
    return out;
}

Pixels draw(Pixel64 a, Pixel64 b, Connectivity c, int w, int h) {
    Pixels out;
    for_each_line_pixel(a, b, c, w, h, [&](int x, int y) { out.emplace_back(x, y); });
    return out;
}

TEST(Line, EightConnectedMatchesTextbookBresenham) {
    std::mt19937 rng(1);
    std::uniform_int_distribution<int> u(0, 63);
    for (int t = 0; t < 3000; ++t) {
        const Pixel64 a{u(rng), u(rng)}, b{u(rng), u(rng)};
        ASSERT_EQ(draw(a, b, Connectivity::k8, 64, 64), bresenham_reference(a, b))
            << a.x << "," << a.y << " -> " << b.x << "," << b.y;
    }
}

TEST(Line, EightConnectedIsTheBestApproximation) {
    // Independent of any implementation: n + 1 pixels, 8-adjacent steps, ends exact, and each
    // pixel within half a pixel of the ideal line along the minor axis.
    std::mt19937 rng(2);
    std::uniform_int_distribution<int> u(0, 99);
    for (int t = 0; t < 2000; ++t) {
        const Pixel64 a{u(rng), u(rng)}, b{u(rng), u(rng)};
        const Pixels p = draw(a, b, Connectivity::k8, 100, 100);
        const std::int64_t dx = b.x - a.x, dy = b.y - a.y;
        const std::int64_t n = std::max(std::llabs(dx), std::llabs(dy));
        ASSERT_EQ(static_cast<std::int64_t>(p.size()), n + 1);
        EXPECT_EQ(p.front(), std::pair(a.x, a.y));
        EXPECT_EQ(p.back(), std::pair(b.x, b.y));
        for (std::size_t k = 0; k < p.size(); ++k) {
            if (k > 0) {
                EXPECT_LE(std::llabs(p[k].first - p[k - 1].first), 1);
                EXPECT_LE(std::llabs(p[k].second - p[k - 1].second), 1);
            }
            if (n == 0) continue;
            const double s = static_cast<double>(k) / static_cast<double>(n);
            const double ix = static_cast<double>(a.x) + s * static_cast<double>(dx);
            const double iy = static_cast<double>(a.y) + s * static_cast<double>(dy);
            EXPECT_LE(std::abs(static_cast<double>(p[k].first) - ix), 0.5 + 1e-9);
            EXPECT_LE(std::abs(static_cast<double>(p[k].second) - iy), 0.5 + 1e-9);
        }
    }
}

TEST(Line, FourConnectedStepsShareAnEdge) {
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> u(0, 63);
    for (int t = 0; t < 2000; ++t) {
        const Pixel64 a{u(rng), u(rng)}, b{u(rng), u(rng)};
        const Pixels p = draw(a, b, Connectivity::k4, 64, 64);
        const std::int64_t adx = std::llabs(b.x - a.x), ady = std::llabs(b.y - a.y);
        ASSERT_EQ(static_cast<std::int64_t>(p.size()), adx + ady + 1);
        EXPECT_EQ(p.front(), std::pair(a.x, a.y));
        EXPECT_EQ(p.back(), std::pair(b.x, b.y));
        for (std::size_t k = 1; k < p.size(); ++k)
            EXPECT_EQ(
                std::llabs(p[k].first - p[k - 1].first) + std::llabs(p[k].second - p[k - 1].second),
                1);
        // It contains the 8-connected line.
        const std::set<std::pair<std::int64_t, std::int64_t>> s(p.begin(), p.end());
        for (const auto& q : draw(a, b, Connectivity::k8, 64, 64)) EXPECT_TRUE(s.contains(q));
    }
}

TEST(Line, ClippingKeepsExactlyTheOnCanvasPixels) {
    std::mt19937 rng(4);
    std::uniform_int_distribution<int> u(-3000, 3000);
    for (const Connectivity c : {Connectivity::k4, Connectivity::k8}) {
        for (int t = 0; t < 400; ++t) {
            const Pixel64 a{u(rng), u(rng) / 40}, b{u(rng) / 50, u(rng)};
            // Unclipped on a canvas holding everything, shifted, then filtered.
            const Pixel64 sa{a.x + 4000, a.y + 4000}, sb{b.x + 4000, b.y + 4000};
            Pixels expected;
            for (const auto& [x, y] : draw(sa, sb, c, 8000, 8000)) {
                const std::int64_t cx = x - 4000, cy = y - 4000;
                if (cx >= 0 && cy >= 0 && cx < 37 && cy < 23) expected.emplace_back(cx, cy);
            }
            ASSERT_EQ(draw(a, b, c, 37, 23), expected) << t;
        }
    }
}

TEST(Line, HugeCoordinatesDrawOnlyTheCanvasPart) {
    // 2e9 pixels long: must not walk them.
    const Pixels p = draw({-1'000'000'000, 5}, {1'000'000'000, 6}, Connectivity::k8, 50, 20);
    ASSERT_EQ(p.size(), 50U);
    for (const auto& [x, y] : p) EXPECT_TRUE(y == 5 || y == 6);
    const Pixels q = draw({-1'000'000'000, -999'999'999}, {1'000'000'000, 1'000'000'001},
                          Connectivity::k4, 50, 20);
    EXPECT_FALSE(q.empty());
    EXPECT_LE(q.size(), 40U);
}

TEST(Line, ContainsAgreesWithDrawing) {
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> u(-5, 25);
    for (const Connectivity c : {Connectivity::k4, Connectivity::k8}) {
        for (int t = 0; t < 300; ++t) {
            const Pixel64 a{u(rng), u(rng)}, b{u(rng), u(rng)};
            std::set<std::pair<std::int64_t, std::int64_t>> drawn;
            for (const auto& [x, y] : draw({a.x + 10, a.y + 10}, {b.x + 10, b.y + 10}, c, 50, 50))
                drawn.emplace(x - 10, y - 10);
            for (int y = -8; y < 30; ++y)
                for (int x = -8; x < 30; ++x)
                    ASSERT_EQ(line_contains(a, b, c, {x, y}), drawn.contains({x, y}));
        }
    }
}

}  // namespace
}  // namespace shadelab::core
