// visualize: "steps" against independent references: the even-odd rule evaluated per pixel
// centre by brute force (every edge, the v1 API's crossing formula, no edge table), and flood fills
// by breadth-first search; the pixel stack's record is replayed on a stack and each step checked
// against the lecture's algorithm (pop the top, repaint it, push its open neighbours in order).
#include "api/fill/fill_steps.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <fstream>
#include <random>
#include <set>

#include "api/fill/fill_request.h"
#include "api/prepare_by_kind.h"
#include "api/png_codec.h"

namespace shadelab::api {
namespace {

using json = nlohmann::json;

json run_steps(const json& body) {
    auto task = prepare_fill(body, Limits{});
    EXPECT_TRUE(task.has_value()) << (task ? "" : task.error().to_json().dump());
    if (!task) return {};
    core::RunControl control;
    auto out = (*task)->run(control);
    EXPECT_TRUE(out.has_value()) << (out ? "" : out.error().to_json().dump());
    if (!out) return {};
    return output_json(*out);
}

/// Crossings of scanline y with every edge of `contours`, by the v1 API's rule, sorted.
std::vector<double> brute_crossings(const json& contours, double y) {
    std::vector<double> xs;
    for (const auto& c : contours) {
        const std::size_t n = c.size();
        for (std::size_t k = 0; k < n; ++k) {
            double x0 = c[k][0], y0 = c[k][1], x1 = c[(k + 1) % n][0], y1 = c[(k + 1) % n][1];
            if (y0 == y1) continue;
            if (y0 > y1) {
                std::swap(x0, x1);
                std::swap(y0, y1);
            }
            if (y0 <= y && y < y1) xs.push_back(x0 + (y - y0) * (x1 - x0) / (y1 - y0));
        }
    }
    std::sort(xs.begin(), xs.end());
    return xs;
}

TEST(FillSteps, ParityRowsMatchTheEvenOddRuleAtEveryPixelCentre) {
    std::mt19937 rng(15);
    std::uniform_real_distribution<double> coord(-4.0, 36.0);
    std::uniform_int_distribution<int> vertices(3, 7);
    for (int trial = 0; trial < 40; ++trial) {
        const int w = 32, h = 24;
        json contours = json::array();
        const int n_contours = 1 + trial % 3;
        for (int c = 0; c < n_contours; ++c) {
            json contour = json::array();
            const int n = vertices(rng);
            for (int k = 0; k < n; ++k) {
                // Half the trials on integer and half-integer coordinates: ties on centres.
                double x = coord(rng), y = coord(rng) * h / w;
                if (trial % 2 == 0) {
                    x = std::round(x * 2) / 2;
                    y = std::round(y * 2) / 2;
                }
                contour.push_back({x, y});
            }
            contours.push_back(contour);
        }
        const json body = {{"width", w},
                           {"height", h},
                           {"visualize", "steps"},
                           {"shapes", {{{"contours", contours}, {"color", {1, 0, 0}}}}}};
        const json doc = run_steps(body);
        ASSERT_EQ(doc["algorithm"], "parity");
        ASSERT_EQ(doc["fills"].size(), 1u);
        const json& fill = doc["fills"][0];
        EXPECT_EQ(fill["shape"], 0);
        // Edges: every vertex starts one, numbered contour by contour.
        std::size_t total = 0;
        for (const auto& c : contours) total += c.size();
        ASSERT_EQ(fill["edges"].size(), total);

        std::set<std::pair<int, int>> from_spans;
        std::map<int, const json*> rows;
        for (const json& row : fill["rows"]) rows[row["y"].get<int>()] = &row;
        for (int j = 0; j < h; ++j) {
            const double y = j + 0.5;
            const std::vector<double> xs = brute_crossings(contours, y);
            if (xs.empty()) {
                EXPECT_FALSE(rows.contains(j)) << "row " << j << " has no crossing";
                continue;
            }
            ASSERT_TRUE(rows.contains(j)) << "trial " << trial << " row " << j;
            const json& row = *rows[j];
            EXPECT_EQ(row["scanline"], y);
            ASSERT_EQ(row["crossings"].size(), xs.size());
            for (std::size_t i = 0; i < xs.size(); ++i) {
                const json& c = row["crossings"][i];
                EXPECT_EQ(c["x"].get<double>(), xs[i]) << "row " << j << " crossing " << i;
                EXPECT_EQ(c["count"], i + 1);
                // The named edge really crosses there.
                const json& e = fill["edges"][c["edge"].get<std::size_t>()];
                const double y0 = e["from"][1], y1 = e["to"][1];
                EXPECT_TRUE(std::min(y0, y1) <= y && y < std::max(y0, y1));
            }
            for (const json& s : row["spans"]) {
                const std::size_t l = s["left"], r = s["right"];
                EXPECT_EQ(l % 2, 0u);
                EXPECT_EQ(r, l + 1);
                for (int x = s["x0"]; x < s["x1"].get<int>(); ++x) {
                    EXPECT_LE(xs[l], x + 0.5);
                    EXPECT_LT(x + 0.5, xs[r]);
                    from_spans.insert({x, j});
                }
            }
        }
        // Brute force: a centre is inside when an odd number of crossings lie at or left of it.
        std::set<std::pair<int, int>> inside;
        for (int j = 0; j < h; ++j) {
            const std::vector<double> xs = brute_crossings(contours, j + 0.5);
            for (int i = 0; i < w; ++i) {
                const auto left = std::count_if(xs.begin(), xs.end(),
                                                [&](double x) { return x <= i + 0.5; });
                if (left % 2 == 1) inside.insert({i, j});
            }
        }
        EXPECT_EQ(from_spans, inside) << "trial " << trial;
        EXPECT_EQ(doc["stats"]["pixels_filled"], inside.size());
    }
}

/// A w x h raster with random black walls (about `density`), as a PNG upload.
struct Raster {
    int w, h;
    std::vector<bool> wall;
    std::string png_base64;
};

Raster random_raster(std::mt19937& rng, int w, int h, double density) {
    Raster r{w, h, std::vector<bool>(static_cast<std::size_t>(w * h)), {}};
    core::Image8 img(w, h, core::Rgb8{255, 255, 255});
    std::bernoulli_distribution wall(density);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (wall(rng)) {
                r.wall[static_cast<std::size_t>(y * w + x)] = true;
                img.set(x, y, core::Rgb8{0, 0, 0});
            }
    const auto png = encode_png(img);
    r.png_base64 = base64_encode(png);
    return r;
}

std::set<std::pair<int, int>> bfs(const Raster& r, int sx, int sy, int conn) {
    std::set<std::pair<int, int>> seen{{sx, sy}};
    std::deque<std::pair<int, int>> q{{sx, sy}};
    while (!q.empty()) {
        auto [x, y] = q.front();
        q.pop_front();
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if ((dx == 0 && dy == 0) || (conn == 4 && dx != 0 && dy != 0)) continue;
                const int nx = x + dx, ny = y + dy;
                if (nx < 0 || ny < 0 || nx >= r.w || ny >= r.h) continue;
                if (r.wall[static_cast<std::size_t>(ny * r.w + nx)]) continue;
                if (seen.insert({nx, ny}).second) q.push_back({nx, ny});
            }
    }
    return seen;
}

TEST(FillSteps, SeedRecordsReplayToTheFloodFillAndTheLecturesStack) {
    std::mt19937 rng(1515);
    for (int trial = 0; trial < 24; ++trial) {
        const Raster r = random_raster(rng, 20 + trial % 5, 14 + trial % 3, 0.3);
        int sx = 0, sy = 0;
        do {
            sx = static_cast<int>(rng() % static_cast<unsigned>(r.w));
            sy = static_cast<int>(rng() % static_cast<unsigned>(r.h));
        } while (r.wall[static_cast<std::size_t>(sy * r.w + sx)]);
        const int conn = trial % 2 == 0 ? 4 : 8;
        const std::string method = trial % 4 < 2 ? "stack" : "span";
        const json body = {{"image", r.png_base64},       {"seeds", {{sx, sy}}},
                           {"connectivity", conn},        {"seed_method", method},
                           {"visualize", "steps"}};
        const json doc = run_steps(body);
        ASSERT_EQ(doc["algorithm"], "seed");
        EXPECT_EQ(doc["seed_method"], method);
        EXPECT_EQ(doc["connectivity"], conn);
        ASSERT_EQ(doc["fills"].size(), 1u);
        const json& fill = doc["fills"][0];
        EXPECT_EQ(fill["seed_index"], 0);
        EXPECT_EQ(fill["seed"], json::array({sx, sy}));
        const json& steps = fill["steps"];
        ASSERT_FALSE(steps.empty());
        EXPECT_TRUE(steps[0]["pop"].is_null());
        EXPECT_EQ(steps[0]["push"], json::array({json::array({sx, sy})}));

        std::vector<std::pair<int, int>> stack;
        std::set<std::pair<int, int>> painted;
        auto open = [&](int x, int y) {
            return x >= 0 && y >= 0 && x < r.w && y < r.h &&
                   !r.wall[static_cast<std::size_t>(y * r.w + x)] && !painted.contains({x, y});
        };
        for (const json& s : steps) {
            if (!s["pop"].is_null()) {
                ASSERT_FALSE(stack.empty());
                const std::pair<int, int> top = stack.back();
                stack.pop_back();
                const std::pair<int, int> p{s["pop"][0], s["pop"][1]};
                ASSERT_EQ(p, top) << "a pop takes the top of the stack";
                if (s["repaint"].is_null()) {
                    EXPECT_FALSE(open(p.first, p.second)) << "skipped only when taken";
                } else {
                    const int y = s["repaint"]["y"], x0 = s["repaint"]["x0"],
                              x1 = s["repaint"]["x1"];
                    EXPECT_EQ(y, p.second);
                    EXPECT_TRUE(x0 <= p.first && p.first < x1);
                    if (method == "stack") {
                        EXPECT_EQ(x1, x0 + 1);
                    }
                    for (int x = x0; x < x1; ++x) {
                        EXPECT_TRUE(open(x, y)) << x << "," << y;
                        painted.insert({x, y});
                    }
                    if (method == "span") {  // a whole run: closed on both sides
                        EXPECT_FALSE(open(x0 - 1, y));
                        EXPECT_FALSE(open(x1, y));
                    }
                    if (method == "stack") {
                        // The lecture's step 6, in the documented order.
                        static const int k4[][2] = {{1, 0}, {0, -1}, {-1, 0}, {0, 1}};
                        static const int k8[][2] = {{1, 0},  {1, -1}, {0, -1}, {-1, -1},
                                                    {-1, 0}, {-1, 1}, {0, 1},  {1, 1}};
                        json expected = json::array();
                        for (int k = 0; k < conn; ++k) {
                            const int* d = conn == 4 ? k4[k] : k8[k];
                            if (open(p.first + d[0], p.second + d[1]))
                                expected.push_back({p.first + d[0], p.second + d[1]});
                        }
                        EXPECT_EQ(s["push"], expected);
                    }
                }
            }
            for (const json& q : s["push"]) stack.push_back({q[0], q[1]});
            EXPECT_EQ(s["stack_size"], stack.size());
        }
        EXPECT_TRUE(stack.empty());
        EXPECT_EQ(painted, bfs(r, sx, sy, conn)) << "trial " << trial;
        EXPECT_EQ(doc["stats"]["pixels_filled"], painted.size());
    }
}

TEST(FillSteps, ShapesInSeedModeRecordTheChosenSeed) {
    const json body = {
        {"width", 24}, {"height", 16}, {"algorithm", "seed"}, {"seed_method", "stack"},
        {"visualize", "steps"},
        {"shapes", {{{"contours", {{{2, 2}, {20, 2}, {20, 13}, {2, 13}}}}, {"color", {0, 0, 1}}}}}};
    const json doc = run_steps(body);
    ASSERT_EQ(doc["fills"].size(), 1u);
    EXPECT_EQ(doc["fills"][0]["shape"], 0);
    EXPECT_TRUE(doc["fills"][0]["seed"].is_array());
    // The interior of the 8-connected outline of [2, 20] x [2, 13]: 17 x 10 pixels.
    EXPECT_EQ(doc["stats"]["pixels_filled"], 17 * 10);
}

TEST(FillSteps, LimitsAre413) {
    const json big = {{"width", 257}, {"height", 256}, {"visualize", "steps"},
                      {"shapes", json::array()}};
    auto task = prepare_fill(big, Limits{});
    ASSERT_FALSE(task.has_value());
    EXPECT_EQ(task.error().status, 413);
    EXPECT_EQ(task.error().errors.at(0).pointer, "/width");
    // 256 x 256 passes the canvas check; an 8-connected pixel stack over the open canvas
    // records about 8 pushes and pops per pixel, past the event budget.
    const json open = {{"width", 256},        {"height", 256},         {"algorithm", "seed"},
                       {"connectivity", 8},   {"seed_method", "stack"}, {"visualize", "steps"},
                       {"shapes", {{{"contours", {{{-1, -1}, {300, -1}, {300, 300}, {-1, 300}}}},
                                    {"seed", {10, 10}}}}}};
    auto t = prepare_fill(open, Limits{});
    ASSERT_TRUE(t.has_value()) << t.error().to_json().dump();
    core::RunControl control;
    auto out = (*t)->run(control);
    ASSERT_FALSE(out.has_value());
    EXPECT_EQ(out.error().status, 413);
    EXPECT_EQ(out.error().errors.at(0).pointer, "/visualize");
}

TEST(FillSteps, TheOpenApiExamplesAreWhatTheServiceAnswers) {
    std::ifstream in(std::string(SHADELAB_SOURCE_DIR) + "/server/openapi.json");
    const json doc = json::parse(in);
    const json& examples = doc["components"]["schemas"]["FillSteps"]["examples"];
    ASSERT_EQ(examples.size(), 2u);
    const json parity = run_steps(
        {{"width", 8}, {"height", 4}, {"visualize", "steps"},
         {"shapes", {{{"contours", {{{1, 0}, {7, 1}, {2, 4}}}}, {"color", {1, 0, 0}}}}}});
    const core::Image8 white(3, 1, core::Rgb8{255, 255, 255});
    const json seed = run_steps({{"image", base64_encode(encode_png(white))},
                                 {"seeds", {{1, 0}}},
                                 {"seed_method", "stack"},
                                 {"visualize", "steps"}});
    for (const auto& [example, actual] : {std::pair{examples[0], parity}, {examples[1], seed}}) {
        json a = actual, e = example;
        a["stats"].erase("time_ms");
        e["stats"].erase("time_ms");
        EXPECT_EQ(a, e) << a.dump();
    }
}

TEST(FillSteps, UnknownVisualizeIsStill422) {
    auto task = prepare_fill({{"width", 4}, {"height", 4}, {"visualize", "stepz"}}, Limits{});
    ASSERT_FALSE(task.has_value());
    EXPECT_EQ(task.error().status, 422);
}

}  // namespace
}  // namespace shadelab::api
