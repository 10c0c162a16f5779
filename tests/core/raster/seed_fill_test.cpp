#include "core/raster/seed_fill.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <random>
#include <set>

#include "core/raster/region_mask.h"

namespace shadelab::core {
namespace {

constexpr Rgb8 kWall{0, 0, 0};
constexpr Rgb8 kFree{255, 255, 255};

/// A plain BFS over the image itself (not the mask): the set the fill must repaint.
/// boundary mode: pixels whose colour is not `wall`; interior mode: colour == seed's.
std::vector<std::uint8_t> bfs_reference(const Image8& img, glm::ivec2 seed, int conn, bool interior,
                                        Rgb8 wall) {
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(img.width * img.height), 0);
    const Rgb8 seed_colour = img.at(seed.x, seed.y);
    auto passable = [&](int x, int y) {
        return interior ? img.at(x, y) == seed_colour : img.at(x, y) != wall;
    };
    std::deque<glm::ivec2> q{seed};
    seen[static_cast<std::size_t>(seed.y * img.width + seed.x)] = 1;
    while (!q.empty()) {
        const glm::ivec2 p = q.front();
        q.pop_front();
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if ((dx == 0 && dy == 0) || (conn == 4 && dx != 0 && dy != 0)) continue;
                const int x = p.x + dx, y = p.y + dy;
                if (!img.contains(x, y) || !passable(x, y)) continue;
                auto& s = seen[static_cast<std::size_t>(y * img.width + x)];
                if (s) continue;
                s = 1;
                q.push_back({x, y});
            }
    }
    return seen;
}

std::vector<std::uint8_t> filled_of(const RegionMask& m) {
    std::vector<std::uint8_t> f(m.cells.size());
    for (std::size_t i = 0; i < f.size(); ++i) f[i] = m.cells[i] == RegionMask::kFilled;
    return f;
}

Image8 random_walls(std::mt19937& rng, int w, int h, double density, int colours) {
    Image8 img(w, h, kFree);
    std::uniform_real_distribution<double> u(0, 1);
    std::uniform_int_distribution<int> col(1, colours);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (u(rng) < density) {
                img.set(x, y, kWall);
            } else {
                const auto c = static_cast<std::uint8_t>(col(rng) * 40);
                img.set(x, y, colours == 1 ? kFree : Rgb8{c, c, 200});
            }
        }
    return img;
}

/// A perfect maze by randomized DFS on odd cells (walls 1 px), corridors 1 px.
Image8 maze(std::mt19937& rng, int cells_w, int cells_h) {
    const int w = 2 * cells_w + 1, h = 2 * cells_h + 1;
    Image8 img(w, h, kWall);
    std::vector<glm::ivec2> stack{{0, 0}};
    std::set<std::pair<int, int>> seen{{0, 0}};
    img.set(1, 1, kFree);
    while (!stack.empty()) {
        const glm::ivec2 c = stack.back();
        std::vector<glm::ivec2> next;
        for (const glm::ivec2 d : {glm::ivec2{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
            const glm::ivec2 n = c + d;
            if (n.x >= 0 && n.y >= 0 && n.x < cells_w && n.y < cells_h &&
                !seen.contains({n.x, n.y}))
                next.push_back(n);
        }
        if (next.empty()) {
            stack.pop_back();
            continue;
        }
        const glm::ivec2 n =
            next[std::uniform_int_distribution<std::size_t>(0, next.size() - 1)(rng)];
        seen.insert({n.x, n.y});
        img.set(2 * n.x + 1, 2 * n.y + 1, kFree);
        img.set(c.x + n.x + 1, c.y + n.y + 1, kFree);  // the wall between c and n
        stack.push_back(n);
    }
    return img;
}

/// A square spiral wall of width 1 (its corridor is 1 px too), optionally with diagonal gaps.
Image8 spiral(int size, bool diagonal_gaps) {
    Image8 img(size, size, kFree);
    int x0 = 0, y0 = 0, x1 = size - 1, y1 = size - 1;
    // Walls on the rings 0, 2, 4, ... each with an opening to the next ring in.
    while (x0 <= x1 && y0 <= y1) {
        for (int x = x0; x <= x1; ++x) img.set(x, y0, kWall);
        for (int y = y0; y <= y1; ++y) img.set(x1, y, kWall);
        for (int x = x0; x <= x1; ++x) img.set(x, y1, kWall);
        for (int y = y0 + 2; y <= y1; ++y) img.set(x0, y, kWall);
        if (y0 + 2 <= y1) img.set(x0 + 1, y0 + 2, kWall);
        if (diagonal_gaps && x0 + 3 <= x1 && y0 + 3 <= y1) img.set(x1, (y0 + y1) / 2, kFree);
        x0 += 2;
        y0 += 2;
        x1 -= 2;
        y1 -= 2;
    }
    return img;
}

struct Case {
    Image8 image;
    std::string name;
};

std::vector<Case> rasters() {
    std::mt19937 rng(2024);
    std::vector<Case> out;
    for (int i = 0; i < 120; ++i) {
        const int w = 1 + static_cast<int>(rng() % 40), h = 1 + static_cast<int>(rng() % 40);
        const double density = 0.05 * static_cast<double>(rng() % 12);
        out.push_back({random_walls(rng, w, h, density, 1 + static_cast<int>(rng() % 3)),
                       "walls" + std::to_string(i)});
    }
    for (int i = 0; i < 30; ++i)
        out.push_back(
            {maze(rng, 2 + static_cast<int>(rng() % 15), 2 + static_cast<int>(rng() % 15)),
             "maze" + std::to_string(i)});
    for (int s : {1, 2, 5, 9, 16, 33, 40}) {
        out.push_back({spiral(s, false), "spiral" + std::to_string(s)});
        out.push_back({spiral(s, true), "spiral_gaps" + std::to_string(s)});
    }
    return out;
}

TEST(SeedFill, MatchesBfsOnRandomRasters) {
    std::mt19937 rng(77);
    int cases = 0;
    std::int64_t filled_total = 0;
    for (const Case& c : rasters()) {
        const Image8& img = c.image;
        for (int s = 0; s < 4; ++s) {
            const glm::ivec2 seed{static_cast<int>(rng() % static_cast<unsigned>(img.width)),
                                  static_cast<int>(rng() % static_cast<unsigned>(img.height))};
            for (const bool interior : {false, true}) {
                if (!interior && img.at(seed.x, seed.y) == kWall) continue;
                for (const int conn : {4, 8}) {
                    const auto ref = bfs_reference(img, seed, conn, interior, kWall);
                    std::vector<std::uint8_t> got[2];
                    for (const SeedFillMethod m :
                         {SeedFillMethod::kPixelStack, SeedFillMethod::kSpan}) {
                        RegionMask mask =
                            interior ? interior_region(img, seed) : boundary_region(img, kWall);
                        std::vector<std::uint32_t> order;
                        const auto st = seed_fill(
                            mask, seed, {conn == 4 ? Connectivity::k4 : Connectivity::k8, m},
                            nullptr, &order);
                        ASSERT_TRUE(st.has_value()) << c.name;
                        const auto f = filled_of(mask);
                        ASSERT_EQ(f, ref) << c.name << " conn " << conn << " interior " << interior
                                          << " method " << static_cast<int>(m);
                        // The order lists each filled pixel once, the seed's run first.
                        ASSERT_EQ(static_cast<std::int64_t>(order.size()), st->pixels);
                        std::vector<std::uint32_t> sorted = order;
                        std::sort(sorted.begin(), sorted.end());
                        EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
                        if (m == SeedFillMethod::kPixelStack) {
                            EXPECT_EQ(order.front(),
                                      static_cast<std::uint32_t>(seed.y * img.width + seed.x));
                        }
                        EXPECT_LE(st->largest_stack, st->pushes);
                        got[m == SeedFillMethod::kSpan] = f;
                        if (interior) {
                            // The same fill straight on the image's colours.
                            RegionMask taken(img.width, img.height);
                            const auto sc = seed_fill_colour(
                                img, taken, seed,
                                {conn == 4 ? Connectivity::k4 : Connectivity::k8, m});
                            ASSERT_TRUE(sc.has_value());
                            EXPECT_EQ(filled_of(taken), ref) << c.name;
                            EXPECT_EQ(sc->pixels, st->pixels);
                        }
                        filled_total += st->pixels;
                    }
                    EXPECT_EQ(got[0], got[1]);
                    ++cases;
                }
            }
        }
    }
    EXPECT_GT(cases, 800);
    EXPECT_GT(filled_total, 100000);
}

TEST(SeedFill, PixelStackFollowsTheLectureNeighbourOrder) {
    // 3x3 open, 4-connected, seed in the centre. Neighbours pushed right, up, left, down, so the
    // last pushed (down) is repainted next; worked by hand from the lecture's steps 1-7.
    RegionMask mask(3, 3);
    std::vector<std::uint32_t> order;
    const auto st =
        seed_fill(mask, {1, 1}, {Connectivity::k4, SeedFillMethod::kPixelStack}, nullptr, &order);
    ASSERT_TRUE(st);
    auto at = [](int x, int y) { return static_cast<std::uint32_t>(y * 3 + x); };
    EXPECT_EQ(order, (std::vector<std::uint32_t>{at(1, 1), at(1, 2), at(0, 2), at(0, 1), at(0, 0),
                                                 at(1, 0), at(2, 0), at(2, 1), at(2, 2)}));
    EXPECT_EQ(st->pushes, 13);
    EXPECT_EQ(st->largest_stack, 5);
    EXPECT_EQ(st->pixels, 9);
}

TEST(SeedFill, SpanFillFillsRowsAndCountsSpans) {
    // Open 5x3 with a wall splitting row 1: spans are whole runs.
    RegionMask mask(5, 3);
    mask.set(2, 1, RegionMask::kBlocked);
    std::vector<std::uint32_t> order;
    const auto st =
        seed_fill(mask, {0, 1}, {Connectivity::k4, SeedFillMethod::kSpan}, nullptr, &order);
    ASSERT_TRUE(st);
    EXPECT_EQ(st->pixels, 14);
    EXPECT_EQ(st->spans, 4);  // [0,2) row 1, row 0, row 2, [3,5) row 1
    EXPECT_EQ(order.front(), 5U);
    EXPECT_EQ(order[1], 6U);
}

TEST(SeedFill, EightConnectivityCrossesDiagonalGaps) {
    // A diagonal wall: 4-connected stays on one side, 8-connected passes between the corners.
    RegionMask four(6, 6), eight(6, 6);
    for (int i = 0; i < 6; ++i) {
        four.set(i, i, RegionMask::kBlocked);
        eight.set(i, i, RegionMask::kBlocked);
    }
    for (const SeedFillMethod m : {SeedFillMethod::kPixelStack, SeedFillMethod::kSpan}) {
        RegionMask a = four, b = eight;
        EXPECT_EQ(seed_fill(a, {5, 0}, {Connectivity::k4, m})->pixels, 15);
        EXPECT_EQ(seed_fill(b, {5, 0}, {Connectivity::k8, m})->pixels, 30);
    }
}

TEST(SeedFill, RejectsBadSeedsAndStopsWhenCanceled) {
    RegionMask mask(4, 4);
    mask.set(1, 1, RegionMask::kBlocked);
    EXPECT_EQ(seed_fill(mask, {4, 0}, {}).error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(seed_fill(mask, {0, -1}, {}).error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(seed_fill(mask, {1, 1}, {}).error().code, ErrorCode::kInvalidArgument);
    for (const SeedFillMethod m : {SeedFillMethod::kPixelStack, SeedFillMethod::kSpan}) {
        RegionMask big(400, 400);
        RunControl control;
        control.request_cancel();
        const auto r = seed_fill(big, {200, 200}, {Connectivity::k4, m}, &control);
        ASSERT_FALSE(r);
        EXPECT_EQ(r.error().code, ErrorCode::kCanceled);
        RegionMask again(400, 400);
        RunControl fine;
        ASSERT_TRUE(seed_fill(again, {200, 200}, {Connectivity::k4, m}, &fine));
        EXPECT_GT(fine.progress(), 0.0);
    }
}

TEST(SeedFill, InteriorRegionRepaintsOnlyTheSeedColour) {
    // Three colours in stripes; the middle stripe only.
    Image8 img(6, 3, {10, 10, 10});
    for (int y = 0; y < 3; ++y)
        for (int x = 2; x < 4; ++x) img.set(x, y, {20, 20, 20});
    RegionMask mask = interior_region(img, {2, 1});
    ASSERT_TRUE(seed_fill(mask, {2, 1}, {Connectivity::k8, SeedFillMethod::kSpan}));
    paint_filled(mask, {1, 2, 3}, img);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 6; ++x)
            EXPECT_EQ(img.at(x, y), (x >= 2 && x < 4 ? Rgb8{1, 2, 3} : Rgb8{10, 10, 10}));
}

}  // namespace
}  // namespace shadelab::core

namespace shadelab::core {
namespace {

TEST(SeedFill, LargeStacksCrossManyBlocks) {
    // An open 600 x 500 area with a few walls: the pixel stack grows to hundreds of thousands of
    // entries (many stack blocks, pushed and popped across their boundaries).
    for (const Connectivity c : {Connectivity::k4, Connectivity::k8}) {
        RegionMask base(600, 500);
        for (int y = 0; y < 400; ++y) base.set(200, y, RegionMask::kBlocked);
        for (int x = 100; x < 600; ++x) base.set(x, 300, RegionMask::kBlocked);
        RegionMask stack = base, span = base;
        const auto a = seed_fill(stack, {10, 10}, {c, SeedFillMethod::kPixelStack});
        const auto b = seed_fill(span, {10, 10}, {c, SeedFillMethod::kSpan});
        ASSERT_TRUE(a && b);
        // Open cells minus the walls ((200, 300) is in both), minus the pocket x > 200, y < 300
        // the two walls close off with the canvas edges (399 x 300).
        EXPECT_EQ(a->pixels, 600 * 500 - (400 + 500 - 1) - 399 * 300);
        EXPECT_EQ(stack.cells, span.cells);
        EXPECT_GT(a->largest_stack, 100000);
    }
}

}  // namespace
}  // namespace shadelab::core
