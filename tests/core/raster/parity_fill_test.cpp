#include "core/raster/parity_fill.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "core/raster/edge_walker.h"
#include "tests/core/raster/raster_test_util.h"

namespace shadelab::core {
namespace {

using testing::even_odd_inside;
using testing::oracle_coverage;
using testing::RecordingSink;
using Spans = std::vector<std::tuple<int, int, int>>;

Spans fill_spans(const std::vector<Contour>& contours, int w, int h) {
    RecordingSink sink(w, h);
    parity_fill(contours, w, h, sink);
    return sink.spans;
}

TEST(ParityFill, SquareFillsCentresInside) {
    // Rows j with 1 <= j + 0.5 < 4 (1, 2, 3); columns 2 <= i + 0.5 < 6 (2..5).
    const std::vector<Contour> square{{{2, 1}, {6, 1}, {6, 4}, {2, 4}}};
    EXPECT_EQ(fill_spans(square, 10, 10), (Spans{{1, 2, 6}, {2, 2, 6}, {3, 2, 6}}));
}

TEST(ParityFill, FractionalSquareUsesCentres) {
    // x in [1.5, 4.5): centres 1.5, 2.5, 3.5 -> i = 1..3; y in [0.6, 2.5): centres 1.5 only.
    const std::vector<Contour> square{{{1.5, 0.6}, {4.5, 0.6}, {4.5, 2.5}, {1.5, 2.5}}};
    EXPECT_EQ(fill_spans(square, 10, 10), (Spans{{1, 1, 4}}));
}

TEST(ParityFill, BowtieFillsTwoWedgesPerRow) {
    // Edges x = 0, x = y, x = 8 - y, x = 8 (derivation in the comment of each row group).
    const std::vector<Contour> bowtie{{{0, 0}, {8, 8}, {8, 0}, {0, 8}}};
    Spans expected;
    for (int j = 0; j < 8; ++j) {
        const double y = j + 0.5;
        const double a = std::min(y, 8 - y), b = std::max(y, 8 - y);
        // [0, a) and [b, 8) in centres: i + 0.5 < a and i + 0.5 >= b.
        const int a_end = static_cast<int>(std::ceil(a - 0.5));
        const int b_first = static_cast<int>(std::ceil(b - 0.5));
        if (a_end > 0) expected.emplace_back(j, 0, a_end);
        if (b_first < 8) expected.emplace_back(j, b_first, 8);
    }
    EXPECT_EQ(fill_spans(bowtie, 8, 8), expected);
    // Spot values: row 0 is [7, 8) only; row 3 is [0, 3) and [4, 8).
    EXPECT_EQ(expected.front(), (std::tuple{0, 7, 8}));
}

TEST(ParityFill, StarLeavesItsCentreEmpty) {
    // A 5-pointed star drawn as one self-intersecting pentagram: even-odd leaves the inner
    // pentagon unfilled and fills the five points.
    Contour star;
    for (int k = 0; k < 5; ++k) {
        const double a = -std::numbers::pi / 2 + k * 4 * std::numbers::pi / 5;
        star.push_back({50 + 40 * std::cos(a), 50 + 40 * std::sin(a)});
    }
    const std::vector<Contour> shapes{star};
    RecordingSink sink(100, 100);
    parity_fill(shapes, 100, 100, sink);
    const std::vector<int> cov = sink.coverage();
    EXPECT_EQ(cov, oracle_coverage(shapes, 100, 100));
    EXPECT_EQ(cov[50 * 100 + 50], 0);  // centre of the inner pentagon
    EXPECT_EQ(cov[15 * 100 + 50], 1);  // in the top point
    // The middle rows cross all four outer edges -> two spans (inner pentagon empty).
    int spans_row_50 = 0;
    for (const auto& [y, x0, x1] : sink.spans) spans_row_50 += y == 50;
    EXPECT_EQ(spans_row_50, 2);
}

TEST(ParityFill, TrianglesSharingAnEdgeCoverEachPixelOnce) {
    // A quad split along a steep diagonal with fractional ends: the union must be exactly the
    // quad and no pixel filled twice.
    const glm::dvec2 a{1.3, 0.7}, b{17.9, 2.2}, c{15.1, 19.6}, d{0.4, 14.8};
    const std::vector<Contour> t1{{a, b, c}}, t2{{a, c, d}}, quad{{a, b, c, d}};
    RecordingSink s1(20, 20), s2(20, 20);
    parity_fill(t1, 20, 20, s1);
    parity_fill(t2, 20, 20, s2);
    std::vector<int> sum = s1.coverage();
    const std::vector<int> c2 = s2.coverage();
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += c2[i];
    EXPECT_EQ(sum, oracle_coverage(quad, 20, 20));
}

TEST(ParityFill, RandomFansCoverThePolygonExactlyOnce) {
    // A convex polygon cut into a fan of triangles around an interior point, edges shared with
    // opposite direction: every pixel is covered as often as by the polygon itself.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    for (int trial = 0; trial < 300; ++trial) {
        const int n = 3 + static_cast<int>(u(rng) * 9);
        const glm::dvec2 centre{12 + 8 * u(rng), 12 + 8 * u(rng)};
        // Jittered even angles keep every gap below pi, so the centre is inside the polygon and
        // the polygon is star-shaped around it.
        Contour poly;
        for (int k = 0; k < n; ++k) {
            const double ang = (k + 0.4 * u(rng)) * 2 * std::numbers::pi / n;
            const double r = 4 + 14 * u(rng);
            poly.push_back(centre + r * glm::dvec2{std::cos(ang), std::sin(ang)});
        }
        std::vector<int> sum(32 * 32, 0);
        for (int k = 0; k < n; ++k) {
            const std::vector<Contour> tri{{centre, poly[static_cast<std::size_t>(k)],
                                            poly[static_cast<std::size_t>((k + 1) % n)]}};
            RecordingSink s(32, 32);
            parity_fill(tri, 32, 32, s);
            const std::vector<int> c = s.coverage();
            for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += c[i];
        }
        // The fan is star-shaped around the centre, so the polygon is simple: coverage 0 or 1.
        const std::vector<Contour> whole{poly};
        ASSERT_EQ(sum, oracle_coverage(whole, 32, 32)) << "trial " << trial;
    }
}

/// Random polygons of every kind against the brute-force oracle.
TEST(ParityFill, MatchesBruteForceOracleOnRandomPolygons) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(0, 1);
    int nonempty = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        const int w = 1 + static_cast<int>(u(rng) * 24);
        const int h = 1 + static_cast<int>(u(rng) * 24);
        const int mode =
            trial % 4;  // 0 fractional, 1 integer, 2 half-integer (on centres), 3 mixed
        auto coord = [&](double extent) {
            const double v = -6 + u(rng) * (extent + 12);  // reaches off the canvas
            switch (mode) {
                case 0:
                    return v;
                case 1:
                    return std::floor(v);
                case 2:
                    return std::floor(v) + 0.5;
                default:
                    return u(rng) < 0.5 ? std::floor(v) : v;
            }
        };
        std::vector<Contour> contours(1 + static_cast<std::size_t>(u(rng) * 3));
        for (Contour& c : contours) {
            const int n = static_cast<int>(u(rng) * 10);  // 0..9 vertices: degenerate ones too
            for (int k = 0; k < n; ++k) {
                if (!c.empty() && u(rng) < 0.1) {
                    c.push_back(c.back());  // duplicate vertex
                } else if (!c.empty() && u(rng) < 0.15) {
                    c.push_back({coord(w), c.back().y});  // horizontal edge
                } else {
                    c.push_back({coord(w), coord(h)});
                }
            }
        }
        RecordingSink sink(w, h);
        const ParityStats stats = parity_fill(contours, w, h, sink);
        const std::vector<int> cov = sink.coverage();
        ASSERT_EQ(cov, oracle_coverage(contours, w, h)) << "trial " << trial;
        std::int64_t pixels = 0;
        for (int v : cov) pixels += v;
        EXPECT_EQ(stats.pixels, pixels);
        EXPECT_EQ(stats.spans, static_cast<std::int64_t>(sink.spans.size()));
        nonempty += pixels > 0;
    }
    EXPECT_GT(nonempty, 2000);  // the test exercises real fills, not just empty ones
}

/// The walker's two-lane first centre (a row's two crossings at once) against the scalar
/// function, which the oracle tests hold to the rule: centres, exact halves, values next to
/// them, both ends of the canvas and beyond, huge values, infinities and NaN, in either lane.
TEST(EdgeWalker, FirstCentresOfTwoLanesAreTheScalarOnes) {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> values = {-inf, inf, std::nan(""), -1e300, 1e300, -3e9, 3e9, 0.0, -0.0};
    for (int i = -3; i <= 40; ++i)
        for (const double f : {0.0, 0.25, 0.5, 0.75}) {
            const double v = i + f;
            values.push_back(v);
            values.push_back(std::nextafter(v, -inf));
            values.push_back(std::nextafter(v, inf));
        }
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-4, 40);
    for (int k = 0; k < 2000; ++k) values.push_back(u(rng));
    for (const int hi : {0, 1, 16, 37})
        for (std::size_t a = 0; a < values.size(); a += 3)
            for (const double b : values) {
                const auto got = first_centres_at_or_after(Lane2(Double2{values[a], b}), 0, hi);
                ASSERT_EQ(got[0], first_centre_at_or_after(values[a], 0, hi)) << values[a];
                ASSERT_EQ(got[1], first_centre_at_or_after(b, 0, hi)) << b;
            }
}

TEST(ParityFill, HoleIsLeftEmpty) {
    const std::vector<Contour> ring{{{0, 0}, {10, 0}, {10, 10}, {0, 10}},
                                    {{3, 3}, {7, 3}, {7, 7}, {3, 7}}};
    RecordingSink sink(10, 10);
    const ParityStats stats = parity_fill(ring, 10, 10, sink);
    EXPECT_EQ(stats.pixels, 100 - 16);
    EXPECT_EQ(sink.coverage()[5 * 10 + 5], 0);
}

TEST(ParityFill, PolygonListedTwiceIsEmpty) {
    const Contour p{{1.2, 0.3}, {9.7, 3.1}, {4.4, 9.9}};
    const std::vector<Contour> twice{p, p};
    EXPECT_TRUE(fill_spans(twice, 12, 12).empty());
}

TEST(ParityFill, DegenerateInputFillsNothing) {
    EXPECT_TRUE(fill_spans({}, 10, 10).empty());
    EXPECT_TRUE(fill_spans({Contour{}}, 10, 10).empty());
    EXPECT_TRUE(fill_spans({Contour{{1, 1}}}, 10, 10).empty());
    EXPECT_TRUE(fill_spans({Contour{{1, 1}, {8, 8}}}, 10, 10).empty());
    EXPECT_TRUE(fill_spans({Contour{{1, 1}, {5, 5}, {9, 9}}}, 10, 10).empty());  // collinear
    EXPECT_TRUE(fill_spans({Contour{{1, 1}, {9, 1}, {5, 1}}}, 10, 10).empty());  // flat
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    RecordingSink sink(10, 10);
    parity_fill(std::vector<Contour>{{{nan, 1}, {inf, 5}, {3, -inf}}}, 10, 10, sink);
    EXPECT_TRUE(fill_spans({Contour{{0, 0}, {9, 0}, {9, 9}}}, 0, 10).empty());
}

TEST(ParityFill, ClipsHugeCoordinates) {
    // A triangle far larger than the canvas covers it entirely, with one span per row.
    const std::vector<Contour> huge{{{-1e9, -1e9}, {1e9, -1e9}, {0, 1e9}}};
    const Spans spans = fill_spans(huge, 7, 5);
    ASSERT_EQ(spans.size(), 5U);
    for (int j = 0; j < 5; ++j)
        EXPECT_EQ(spans[static_cast<std::size_t>(j)], (std::tuple{j, 0, 7}));
}

TEST(ParityFill, FilledAreaApproachesShoelaceArea) {
    // |pixels - area| is bounded by the boundary's length (each pixel the boundary passes
    // through may go either way) plus a pixel per vertex.
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> u(0, 200);
    for (int trial = 0; trial < 50; ++trial) {
        Contour tri{{u(rng), u(rng)}, {u(rng), u(rng)}, {u(rng), u(rng)}};
        double area = 0, perimeter = 0;
        for (std::size_t k = 0; k < 3; ++k) {
            const glm::dvec2 a = tri[k], b = tri[(k + 1) % 3];
            area += a.x * b.y - b.x * a.y;
            perimeter += std::hypot(b.x - a.x, b.y - a.y);
        }
        area = std::abs(area) / 2;
        RecordingSink sink(200, 200);
        const ParityStats stats = parity_fill(std::vector<Contour>{tri}, 200, 200, sink);
        EXPECT_NEAR(static_cast<double>(stats.pixels), area, perimeter + 3) << trial;
    }
}

/// Records crossings so their edge numbers and parameters can be checked against geometry.
class CrossingRecorder : public CrossingSink {
  public:
    void span(int y, int x0, int x1, const EdgeCrossing& l, const EdgeCrossing& r) override {
        rows.push_back({y, x0, x1, l, r});
    }
    struct Row {
        int y, x0, x1;
        EdgeCrossing l, r;
    };
    std::vector<Row> rows;
};

TEST(ParityFill, CrossingsNameTheirEdgeAndParameter) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-4, 36);
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<Contour> contours(1 + static_cast<std::size_t>(trial % 3));
        std::vector<glm::dvec2> all;  // vertices in global edge order
        std::vector<std::pair<std::size_t, std::size_t>> edge_ends;
        for (Contour& c : contours) {
            const std::size_t n = 3 + static_cast<std::size_t>(trial % 5);
            for (std::size_t k = 0; k < n; ++k) c.push_back({u(rng), u(rng)});
            const std::size_t base = all.size();
            for (std::size_t k = 0; k < n; ++k)
                edge_ends.emplace_back(base + k, base + (k + 1) % n);
            all.insert(all.end(), c.begin(), c.end());
        }
        CrossingRecorder rec;
        RecordingSink plain(32, 32);
        parity_fill(contours, 32, 32, rec);
        parity_fill(contours, 32, 32, plain);
        ASSERT_EQ(rec.rows.size(), plain.spans.size());
        for (std::size_t s = 0; s < rec.rows.size(); ++s) {
            const auto& row = rec.rows[s];
            EXPECT_EQ(std::tuple(row.y, row.x0, row.x1), plain.spans[s]);
            EXPECT_LE(row.l.x, row.r.x);
            for (const EdgeCrossing& e : {row.l, row.r}) {
                ASSERT_LT(e.edge, edge_ends.size());
                const glm::dvec2 a = all[edge_ends[e.edge].first];
                const glm::dvec2 b = all[edge_ends[e.edge].second];
                EXPECT_GE(e.t, 0.0);
                EXPECT_LE(e.t, 1.0);
                const glm::dvec2 p = a + e.t * (b - a);
                EXPECT_NEAR(p.y, row.y + 0.5, 1e-9);
                EXPECT_NEAR(p.x, e.x, 1e-9);
            }
            // The span's pixel centres lie between its crossings.
            EXPECT_LE(row.l.x, row.x0 + 0.5);
            EXPECT_LT(row.x1 - 0.5, row.r.x);
        }
    }
}

}  // namespace
}  // namespace shadelab::core
