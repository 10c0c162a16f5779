#include "core/raster/outline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/raster/seed_fill.h"
#include "tests/core/raster/raster_test_util.h"

namespace shadelab::core {
namespace {

/// Distance from p to segment ab.
double segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 ab = b - a;
    const double len2 = ab.x * ab.x + ab.y * ab.y;
    double t = len2 > 0 ? ((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    const glm::dvec2 d = p - (a + t * ab);
    return std::sqrt(d.x * d.x + d.y * d.y);
}

/// Random star-shaped (simple) polygons, or arbitrary (self-intersecting) ones, well inside a
/// 64 x 64 canvas.
Contour random_polygon(std::mt19937& rng, bool simple) {
    std::uniform_real_distribution<double> u(0, 1);
    const int n = 3 + static_cast<int>(u(rng) * 10);
    Contour c;
    const glm::dvec2 centre{32 + 6 * (u(rng) - 0.5), 32 + 6 * (u(rng) - 0.5)};
    for (int k = 0; k < n; ++k) {
        if (simple) {
            const double a = (k + 0.8 * u(rng)) * 2 * std::numbers::pi / n;
            const double r = 3 + 24 * u(rng);
            c.push_back(centre + r * glm::dvec2{std::cos(a), std::sin(a)});
        } else {
            c.push_back({4 + 56 * u(rng), 4 + 56 * u(rng)});
        }
    }
    return c;
}

struct LeakResult {
    bool leaked = false;   // reached the canvas border
    bool strayed = false;  // a filled centre far outside the polygon
    bool filled = false;
};

LeakResult fill_inside(const std::vector<Contour>& shape, Connectivity fill, Connectivity outline,
                       SeedFillMethod method) {
    LeakResult r;
    RegionMask mask = outline_region(shape, outline, 64, 64);
    const auto seed = interior_seed(shape, mask);
    if (!seed) return r;
    const auto st = seed_fill(mask, *seed, {fill, method});
    EXPECT_TRUE(st.has_value());
    r.filled = st->pixels > 0;
    // The polygon through the vertex pixels' centres: the outline follows it within a pixel.
    std::vector<Contour> centred = shape;
    for (Contour& c : centred)
        for (glm::dvec2& v : c) v = glm::dvec2{std::floor(v.x) + 0.5, std::floor(v.y) + 0.5};
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            if (mask.at(x, y) != RegionMask::kFilled) continue;
            if (x == 0 || y == 0 || x == 63 || y == 63) r.leaked = true;
            const glm::dvec2 p{x + 0.5, y + 0.5};
            if (testing::even_odd_inside(centred, p.x, p.y)) continue;
            double d = 1e9;
            for (const Contour& c : centred)
                for (std::size_t k = 0; k < c.size(); ++k)
                    d = std::min(d, segment_distance(p, c[k], c[(k + 1) % c.size()]));
            if (d > 1.0) r.strayed = true;
        }
    return r;
}

TEST(Outline, SealingOutlinesNeverLeak) {
    std::mt19937 rng(11);
    int filled = 0;
    for (int t = 0; t < 600; ++t) {
        const std::vector<Contour> shape{random_polygon(rng, t % 3 != 0)};
        for (const Connectivity fill : {Connectivity::k4, Connectivity::k8}) {
            const SeedFillMethod m = t % 2 ? SeedFillMethod::kSpan : SeedFillMethod::kPixelStack;
            const LeakResult r = fill_inside(shape, fill, sealing_outline(fill), m);
            ASSERT_FALSE(r.leaked) << "trial " << t << " fill " << static_cast<int>(fill);
            ASSERT_FALSE(r.strayed) << "trial " << t << " fill " << static_cast<int>(fill);
            filled += r.filled;
        }
    }
    EXPECT_GT(filled, 1000);
}

TEST(Outline, EightConnectedFillLeaksThroughAnEightConnectedOutline) {
    // The reason for the pairing: the test above would catch the wrong one.
    std::mt19937 rng(12);
    int leaks = 0;
    for (int t = 0; t < 200; ++t) {
        const std::vector<Contour> shape{random_polygon(rng, true)};
        leaks +=
            fill_inside(shape, Connectivity::k8, Connectivity::k8, SeedFillMethod::kSpan).leaked;
    }
    EXPECT_GT(leaks, 20);
}

TEST(Outline, VertexPixelIsFloor) {
    EXPECT_EQ(vertex_pixel({3.99, -0.01}), (Pixel64{3, -1}));
    EXPECT_EQ(vertex_pixel({-1e300, 1e300}).x, -(std::int64_t{1} << 50));
    EXPECT_EQ(vertex_pixel({std::nan(""), 2.0}), (Pixel64{0, 2}));
}

TEST(Outline, ContainsAgreesWithTheMask) {
    std::mt19937 rng(13);
    for (int t = 0; t < 100; ++t) {
        const std::vector<Contour> shape{random_polygon(rng, t % 2 == 0)};
        for (const Connectivity c : {Connectivity::k4, Connectivity::k8}) {
            const RegionMask mask = outline_region(shape, c, 64, 64);
            for (int y = 0; y < 64; ++y)
                for (int x = 0; x < 64; ++x)
                    ASSERT_EQ(outline_contains(shape, c, {x, y}),
                              mask.at(x, y) == RegionMask::kBlocked);
        }
    }
}

TEST(Outline, InteriorSeedIsInsideAndOffTheOutline) {
    std::mt19937 rng(14);
    for (int t = 0; t < 300; ++t) {
        const std::vector<Contour> shape{random_polygon(rng, t % 2 == 0)};
        const RegionMask mask = outline_region(shape, Connectivity::k8, 64, 64);
        const auto seed = interior_seed(shape, mask);
        if (!seed) continue;
        EXPECT_TRUE(testing::even_odd_inside(shape, seed->x + 0.5, seed->y + 0.5));
        EXPECT_FALSE(outline_contains(shape, Connectivity::k8, {seed->x, seed->y}));
    }
    // A sliver thinner than its outline has no interior pixel: nothing to seed.
    const std::vector<Contour> sliver{{{2.2, 2.2}, {30.7, 3.1}, {2.4, 2.9}}};
    const RegionMask m = outline_region(sliver, Connectivity::k4, 64, 64);
    EXPECT_FALSE(interior_seed(sliver, m).has_value());
    // A square's interior rows 11..19 all have the longest run (x 11..19): the first row, middle.
    const std::vector<Contour> square{{{10, 10}, {20, 10}, {20, 20}, {10, 20}}};
    const RegionMask ms = outline_region(square, Connectivity::k8, 64, 64);
    EXPECT_EQ(interior_seed(square, ms), (glm::ivec2{15, 11}));
}

TEST(Outline, SquareOutlineAndFillPartitionTheSquare) {
    // Outline pixels of the square 10..20 are its border ring; seed filling the inside gives the
    // 9 x 9 interior, for both connectivities.
    const std::vector<Contour> square{{{10, 10}, {20, 10}, {20, 20}, {10, 20}}};
    for (const Connectivity fill : {Connectivity::k4, Connectivity::k8}) {
        RegionMask mask = outline_region(square, sealing_outline(fill), 32, 32);
        std::int64_t blocked = 0;
        for (auto c : mask.cells) blocked += c == RegionMask::kBlocked;
        EXPECT_EQ(blocked, 40);  // 11 x 11 ring
        EXPECT_EQ(seed_fill(mask, {15, 15}, {fill, SeedFillMethod::kSpan})->pixels, 81);
    }
}

}  // namespace
}  // namespace shadelab::core
