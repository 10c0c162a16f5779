#include "core/raster/fill_scene.h"

#include <gtest/gtest.h>

#include <deque>
#include <random>

#include "core/raster/outline.h"
#include "tests/core/raster/raster_test_util.h"

namespace shadelab::core {
namespace {

constexpr Rgb8 kWhite{255, 255, 255}, kRed{255, 0, 0}, kBlack{0, 0, 0}, kBlue{0, 0, 255};

FillScene triangle_scene(FillAlgorithm algorithm) {
    FillScene s;
    s.width = 64;
    s.height = 48;
    s.algorithm = algorithm;
    s.shapes.push_back({{{{4, 4}, {60, 10}, {30, 44}}}, kRed, kBlack, std::nullopt});
    return s;
}

TEST(FillScene, ParityPaintsOracleInsideAndOutlineOnTop) {
    FillScene s = triangle_scene(FillAlgorithm::kParity);
    Image8 out;
    const auto st = fill_scene(s, out, nullptr);
    ASSERT_TRUE(st);
    const auto& contours = s.shapes[0].contours;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            Rgb8 expected = testing::even_odd_inside(contours, x + 0.5, y + 0.5) ? kRed : kWhite;
            if (outline_contains(contours, Connectivity::k8, {x, y})) expected = kBlack;
            ASSERT_EQ(out.at(x, y), expected) << x << "," << y;
        }
    EXPECT_GT(st->pixels_filled, 900);
    // Without `outline`, none is drawn.
    s.shapes[0].outline.reset();
    ASSERT_TRUE(fill_scene(s, out, nullptr));
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) ASSERT_NE(out.at(x, y), kBlack);
}

/// BFS from the seed over the pixels not on the outline (membership by line_contains).
std::vector<std::uint8_t> bfs_inside_outline(const std::vector<Contour>& c, Connectivity fill,
                                             glm::ivec2 seed, int w, int h) {
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(w * h), 0);
    std::deque<glm::ivec2> q{seed};
    seen[static_cast<std::size_t>(seed.y * w + seed.x)] = 1;
    while (!q.empty()) {
        const glm::ivec2 p = q.front();
        q.pop_front();
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if ((dx == 0 && dy == 0) || (fill == Connectivity::k4 && dx != 0 && dy != 0))
                    continue;
                const int x = p.x + dx, y = p.y + dy;
                if (x < 0 || y < 0 || x >= w || y >= h) continue;
                auto& s = seen[static_cast<std::size_t>(y * w + x)];
                if (s || outline_contains(c, sealing_outline(fill), {x, y})) continue;
                s = 1;
                q.push_back({x, y});
            }
    }
    return seen;
}

TEST(FillScene, SeedShapesFillInsideTheirOutline) {
    for (const Connectivity conn : {Connectivity::k4, Connectivity::k8}) {
        for (const SeedFillMethod m : {SeedFillMethod::kPixelStack, SeedFillMethod::kSpan}) {
            FillScene s = triangle_scene(FillAlgorithm::kSeed);
            s.seed_options = {conn, m};
            s.shapes[0].seed = glm::ivec2{30, 20};
            Image8 out;
            const auto st = fill_scene(s, out, nullptr);
            ASSERT_TRUE(st);
            const auto ref = bfs_inside_outline(s.shapes[0].contours, conn, {30, 20}, 64, 48);
            std::int64_t n = 0;
            for (int y = 0; y < 48; ++y)
                for (int x = 0; x < 64; ++x) {
                    const bool on_outline =
                        outline_contains(s.shapes[0].contours, sealing_outline(conn), {x, y});
                    const Rgb8 expected = ref[static_cast<std::size_t>(y * 64 + x)] ? kRed
                                          : on_outline                              ? kBlack
                                                                                    : kWhite;
                    ASSERT_EQ(out.at(x, y), expected) << x << "," << y;
                    n += ref[static_cast<std::size_t>(y * 64 + x)];
                }
            EXPECT_EQ(st->pixels_filled, n);
            EXPECT_GT(st->largest_stack, 0);
            // Without a seed the service picks one in the same (only) interior component.
            s.shapes[0].seed.reset();
            Image8 chosen;
            const auto st2 = fill_scene(s, chosen, nullptr);
            ASSERT_TRUE(st2);
            EXPECT_EQ(chosen.rgb, out.rgb);
            EXPECT_EQ(st2->seeds_chosen, 1);
        }
    }
}

TEST(FillScene, SeedFillOfConvexShapeMatchesParityExceptOnTheBoundary) {
    // STYLE.md's property: inside a convex outline, seed fill = parity fill up to boundary pixels.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    for (int t = 0; t < 60; ++t) {
        FillScene s;
        s.width = s.height = 64;
        s.algorithm = FillAlgorithm::kSeed;
        Contour c;
        for (int k = 0; k < 6; ++k) {
            const double a = k * 2 * 3.14159265358979 / 6 + 0.3 * u(rng);
            c.push_back({32 + 25 * std::cos(a), 32 + 25 * std::sin(a)});
        }
        s.shapes.push_back({{c}, kRed, kBlack, std::nullopt});
        Image8 seed_out, parity_out;
        ASSERT_TRUE(fill_scene(s, seed_out, nullptr));
        s.algorithm = FillAlgorithm::kParity;
        s.shapes[0].outline.reset();
        ASSERT_TRUE(fill_scene(s, parity_out, nullptr));
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                if ((seed_out.at(x, y) == kRed) == (parity_out.at(x, y) == kRed)) continue;
                bool near = false;  // within one pixel of the outline
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx)
                        near |= outline_contains(s.shapes[0].contours, Connectivity::k8,
                                                 {x + dx, y + dy});
                ASSERT_TRUE(near) << t << ": " << x << "," << y;
            }
    }
}

TEST(FillScene, ImageSeedsUseTheUploadedPixels) {
    // Two boxes drawn in black on white; seeds in both and a second seed in the first.
    Image8 img(20, 10, kWhite);
    for (int x = 0; x < 20; ++x) {
        img.set(x, 0, kBlack);
        img.set(x, 9, kBlack);
    }
    for (int y = 0; y < 10; ++y) {
        img.set(0, y, kBlack);
        img.set(10, y, kBlack);
        img.set(19, y, kBlack);
    }
    FillScene s;
    s.algorithm = FillAlgorithm::kSeed;
    s.image = img;
    s.seeds = {{3, 3}, {15, 5}, {5, 5}};
    s.fill_color = kBlue;
    Image8 out;
    const auto st = fill_scene(s, out, nullptr);
    ASSERT_TRUE(st);
    EXPECT_EQ(st->pixels_filled, 2 * 8 * 9 - 8);  // boxes 9 x 8 and 8 x 8
    EXPECT_EQ(st->seeds_skipped, 1);
    EXPECT_EQ(out.at(5, 5), kBlue);
    EXPECT_EQ(out.at(15, 5), kBlue);
    EXPECT_EQ(out.at(10, 5), kBlack);
    // Interior: repaint the black frame (8-connected, the seed's colour).
    s.region = FillRegion::kInterior;
    s.seeds = {{10, 4}};
    s.seed_options.connectivity = Connectivity::k8;
    ASSERT_TRUE(fill_scene(s, out, nullptr));
    EXPECT_EQ(out.at(0, 0), kBlue);
    EXPECT_EQ(out.at(19, 9), kBlue);
    EXPECT_EQ(out.at(5, 5), kWhite);
}

TEST(FillScene, OrderPictureRampsFromFirstToLast) {
    EXPECT_EQ(order_ramp(0), kBlue);
    EXPECT_EQ(order_ramp(1), kRed);
    EXPECT_EQ(order_ramp(0.5), (Rgb8{0, 255, 0}));
    FillScene s;
    s.width = 5;
    s.height = 1;
    s.algorithm = FillAlgorithm::kSeed;
    s.image = Image8(5, 1, kWhite);
    s.seeds = {{0, 0}};
    s.visualize_order = true;
    s.seed_options.method = SeedFillMethod::kPixelStack;
    Image8 out;
    ASSERT_TRUE(fill_scene(s, out, nullptr));
    for (int x = 0; x < 5; ++x) EXPECT_EQ(out.at(x, 0), order_ramp(x / 4.0));
}

TEST(FillScene, CancelStops) {
    FillScene s = triangle_scene(FillAlgorithm::kSeed);
    RunControl control;
    control.request_cancel();
    Image8 out;
    const auto r = fill_scene(s, out, &control);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, ErrorCode::kCanceled);
}

}  // namespace
}  // namespace shadelab::core
