#include "api/fill/fill_request.h"

#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "api/json_parse.h"
#include "api/prepare_by_kind.h"
#include "api/png_codec.h"
#include "core/raster/outline.h"
#include "tests/core/raster/raster_test_util.h"

namespace shadelab::api {
namespace {

using core::Rgb8;
using json = nlohmann::json;

json parse(const std::string& text) {
    auto j = parse_json_strict(text);
    EXPECT_TRUE(j.has_value()) << text;
    return j.value_or(json());
}

core::Image8 run_ok(const json& body, nlohmann::json* stats = nullptr) {
    auto task = prepare_fill(body, Limits{});
    EXPECT_TRUE(task.has_value()) << (task ? "" : task.error().to_json().dump());
    if (!task) return {};
    core::RunControl control;
    auto out = (*task)->run(control);
    EXPECT_TRUE(out.has_value());
    if (!out) return {};
    auto& img = std::get<ImageOutput>(*out);
    if (stats) *stats = img.stats;
    EXPECT_EQ(control.progress(), 1.0);
    return img.image;
}

std::string png_b64(const core::Image8& img) { return base64_encode(encode_png(img)); }

TEST(FillRequest, ParityMatchesTheEvenOddOracle) {
    const json body = parse(R"({"width": 40, "height": 30, "background": [1, 1, 1],
        "shapes": [{"contours": [[[2.5, 1.2], [37.9, 8.1], [12.2, 28.7], [30.1, 27.3], [3.3, 14.4]],
                                 [[10, 10], [20, 10], [20, 18], [10, 18]]],
                    "color": [0, 0, 1]}]})");
    nlohmann::json stats;
    const core::Image8 img = run_ok(body, &stats);
    ASSERT_EQ(img.width, 40);
    ASSERT_EQ(img.height, 30);
    const std::vector<core::Contour> contours{
        {{2.5, 1.2}, {37.9, 8.1}, {12.2, 28.7}, {30.1, 27.3}, {3.3, 14.4}},
        {{10, 10}, {20, 10}, {20, 18}, {10, 18}}};
    std::int64_t inside = 0;
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            const bool in = core::testing::even_odd_inside(contours, x + 0.5, y + 0.5);
            inside += in;
            ASSERT_EQ(img.at(x, y), in ? (Rgb8{0, 0, 255}) : (Rgb8{255, 255, 255}))
                << x << "," << y;
        }
    EXPECT_EQ(stats["pixels_filled"], inside);
    EXPECT_EQ(stats["algorithm"], "parity");
}

TEST(FillRequest, SeedFillMatchesBfsInsideTheOutline) {
    for (const int conn : {4, 8}) {
        json body = parse(R"({"width": 64, "height": 48, "algorithm": "seed", "region": "boundary",
            "shapes": [{"contours": [[[4, 4], [60, 10], [30, 44]]], "color": [1, 0, 0],
                        "outline": [0, 0, 0], "seed": [30, 20]}]})");
        body["connectivity"] = conn;
        nlohmann::json stats;
        const core::Image8 img = run_ok(body, &stats);
        const std::vector<core::Contour> c{{{4, 4}, {60, 10}, {30, 44}}};
        const auto outline = conn == 4 ? core::Connectivity::k8 : core::Connectivity::k4;
        // BFS through pixels off the outline.
        std::vector<int> seen(64 * 48, 0);
        std::deque<std::pair<int, int>> q{{30, 20}};
        seen[20 * 64 + 30] = 1;
        while (!q.empty()) {
            auto [x, y] = q.front();
            q.pop_front();
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if ((dx || dy) == 0 || (conn == 4 && dx && dy)) continue;
                    const int nx = x + dx, ny = y + dy;
                    if (nx < 0 || ny < 0 || nx >= 64 || ny >= 48 || seen[ny * 64 + nx]) continue;
                    if (core::outline_contains(c, outline, {nx, ny})) continue;
                    seen[ny * 64 + nx] = 1;
                    q.push_back({nx, ny});
                }
        }
        std::int64_t n = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) {
                const bool filled = seen[y * 64 + x] != 0;
                n += filled;
                ASSERT_EQ(img.at(x, y) == (Rgb8{255, 0, 0}), filled) << x << "," << y;
                if (core::outline_contains(c, outline, {x, y})) {
                    ASSERT_EQ(img.at(x, y), (Rgb8{0, 0, 0}));
                }
            }
        EXPECT_EQ(stats["pixels_filled"], n);
        EXPECT_GT(stats["largest_stack"].get<int>(), 0);
    }
}

TEST(FillRequest, StackAndSpanGiveTheSamePixelsButOtherOrders) {
    json body = parse(R"({"width": 50, "height": 40, "algorithm": "seed", "connectivity": 4,
        "shapes": [{"contours": [[[3, 3], [46, 8], [20, 37]]], "color": [1, 0, 0]}]})");
    json stack = body, span = body;
    stack["seed_method"] = "stack";
    span["seed_method"] = "span";
    EXPECT_EQ(run_ok(stack).rgb, run_ok(span).rgb);
    stack["visualize"] = "order";
    span["visualize"] = "order";
    EXPECT_NE(run_ok(stack).rgb, run_ok(span).rgb);
}

TEST(FillRequest, ImageSeedsRepaintTheirRegions) {
    core::Image8 src(30, 20, {255, 255, 255});
    for (int y = 0; y < 20; ++y) src.set(15, y, {0, 0, 0});  // a wall splits the image
    json body = {{"image", png_b64(src)}, {"seeds", {{3, 3}}}, {"fill_color", {0, 1, 0}}};
    const core::Image8 img = run_ok(body);
    ASSERT_EQ(img.width, 30);
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 30; ++x)
            ASSERT_EQ(img.at(x, y), (x < 15 ? Rgb8{0, 255, 0} : src.at(x, y)));
    // Interior mode, 8-connected, repaints the wall.
    body["region"] = "interior";
    body["seeds"] = {{15, 7}};
    body["width"] = 30;
    const core::Image8 wall = run_ok(body);
    for (int y = 0; y < 20; ++y) EXPECT_EQ(wall.at(15, y), (Rgb8{0, 255, 0}));
    EXPECT_EQ(wall.at(3, 3), (Rgb8{255, 255, 255}));
}

TEST(FillRequest, SameRequestSameBytes) {
    const json body =
        parse(R"({"width": 64, "height": 48, "algorithm": "seed", "visualize": "order",
        "shapes": [{"contours": [[[4, 4], [60, 10], [30, 44]]], "color": [1, 0, 0]}]})");
    EXPECT_EQ(encode_png(run_ok(body)), encode_png(run_ok(body)));
}

TEST(FillRequest, CanceledRunIs409) {
    auto task = prepare_fill(parse(R"({"width": 64, "height": 48,
        "shapes": [{"contours": [[[4, 4], [60, 10], [30, 44]]]}]})"),
                             Limits{});
    ASSERT_TRUE(task);
    core::RunControl control;
    control.request_cancel();
    auto out = (*task)->run(control);
    ASSERT_FALSE(out);
    EXPECT_EQ(out.error().status, 409);
    EXPECT_EQ((*task)->pixels(), 64 * 48);
}

TEST(FillRequest, ExamplesRun) {
    int n = 0;
    for (const auto& e :
         std::filesystem::directory_iterator(SHADELAB_SOURCE_DIR "/examples/fill")) {
        if (e.path().extension() != ".json") continue;
        std::ifstream in(e.path());
        std::stringstream ss;
        ss << in.rdbuf();
        const core::Image8 img = run_ok(parse(ss.str()));
        EXPECT_GT(img.width, 0) << e.path();
        ++n;
    }
    EXPECT_GE(n, 4);
}

struct Bad {
    std::string body;
    int status;
    std::string pointer;
};

std::string tiny_png_b64() { return png_b64(core::Image8(8, 6, {255, 255, 255})); }

std::string huge_png_b64() {
    auto png = encode_png(core::Image8(8, 8));
    for (std::size_t off : {16u, 20u}) {
        png[off] = 0;
        png[off + 1] = 1;
        png[off + 2] = 0x86;
        png[off + 3] = 0xa0;  // 100000
    }
    return base64_encode(png);
}

TEST(FillRequest, BadRequestsNameTheirField) {
    const std::string tri = R"("contours": [[[4, 4], [60, 10], [30, 44]]])";
    const std::string img = "\"" + tiny_png_b64() + "\"";
    const std::vector<Bad> cases = {
        {R"([1, 2])", 422, ""},
        {R"({"height": 10})", 422, "/width"},
        {R"({"width": 10})", 422, "/height"},
        {R"({"width": 0, "height": 10})", 422, "/width"},
        {R"({"width": 10.5, "height": 10})", 422, "/width"},
        {R"({"width": "10", "height": 10})", 422, "/width"},
        {R"({"width": -3, "height": 10})", 422, "/width"},
        {R"({"width": 9000, "height": 10})", 413, "/width"},
        {R"({"width": 10, "height": 100000000000})", 413, "/height"},
        {R"({"width": 8192, "height": 8192})", 413, "/width"},
        {R"({"width": 10, "height": 10, "shapez": []})", 422, "/shapez"},
        {R"({"width": 10, "height": 10, "algorithm": "flood"})", 422, "/algorithm"},
        {R"({"width": 10, "height": 10, "connectivity": 6})", 422, "/connectivity"},
        {R"({"width": 10, "height": 10, "connectivity": "4"})", 422, "/connectivity"},
        {R"({"width": 10, "height": 10, "region": "inside"})", 422, "/region"},
        {R"({"width": 10, "height": 10, "visualize": "heat"})", 422, "/visualize"},
        {R"({"width": 10, "height": 10, "seed_method": "queue"})", 422, "/seed_method"},
        {R"({"width": 10, "height": 10, "background": [2, 0, 0]})", 422, "/background/0"},
        {R"({"width": 10, "height": 10, "background": "white"})", 422, "/background"},
        {R"({"width": 10, "height": 10, "fill_color": [0, 0]})", 422, "/fill_color"},
        {R"({"width": 10, "height": 10, "shapes": {}})", 422, "/shapes"},
        {R"({"width": 10, "height": 10, "shapes": [3]})", 422, "/shapes/0"},
        {R"({"width": 10, "height": 10, "shapes": [{}]})", 422, "/shapes/0/contours"},
        {R"({"width": 10, "height": 10, "shapes": [{"contours": []}]})", 422, "/shapes/0/contours"},
        {R"({"width": 10, "height": 10, "shapes": [{"contours": [5]}]})", 422,
         "/shapes/0/contours/0"},
        {R"({"width": 10, "height": 10, "shapes": [{"contours": [[[1, 2], [3]]]}]})", 422,
         "/shapes/0/contours/0/1"},
        {R"({"width": 10, "height": 10, "shapes": [{"contours": [[[1, 2], [3, "a"]]]}]})", 422,
         "/shapes/0/contours/0/1/1"},
        {R"({"width": 10, "height": 10, "shapes": [{"contours": [[[1e300, 2], [3, 4]]]}]})", 422,
         "/shapes/0/contours/0/0/0"},
        {R"({"width": 10, "height": 10, "shapes": [{)" + tri + R"(, "colour": [1, 0, 0]}]})", 422,
         "/shapes/0/colour"},
        {R"({"width": 10, "height": 10, "shapes": [{)" + tri + R"(, "color": [1, 0]}]})", 422,
         "/shapes/0/color"},
        {R"({"width": 10, "height": 10, "shapes": [{)" + tri + R"(, "outline": [1, 0, -1]}]})", 422,
         "/shapes/0/outline/2"},
        {R"({"width": 64, "height": 48, "algorithm": "seed", "shapes": [{)" + tri +
             R"(, "seed": [64, 3]}]})",
         422, "/shapes/0/seed"},
        {R"({"width": 64, "height": 48, "algorithm": "seed", "shapes": [{)" + tri +
             R"(, "seed": [1.5, 3]}]})",
         422, "/shapes/0/seed/0"},
        {R"({"width": 64, "height": 48, "algorithm": "seed", "shapes": [{)" + tri +
             R"(, "seed": [4, 4]}]})",
         422, "/shapes/0/seed"},  // the vertex pixel is on the outline
        {R"({"width": 64, "height": 48, "algorithm": "seed", "shapes": [{)" + tri +
             R"(, "seed": [1, 2, 3]}]})",
         422, "/shapes/0/seed"},
        {R"({"image": "@@not base64@@"})", 422, "/image"},
        {R"({"image": 12})", 422, "/image"},
        {R"({"image": "aGVsbG8gd29ybGQ="})", 422, "/image"},  // "hello world"
        {R"({"image": ")" + huge_png_b64() + R"(", "seeds": [[0, 0]]})", 413, "/image"},
        {R"({"image": )" + img + R"(})", 422, "/seeds"},
        {R"({"image": )" + img + R"(, "seeds": []})", 422, "/seeds"},
        {R"({"image": )" + img + R"(, "seeds": [[8, 0]]})", 422, "/seeds/0"},
        {R"({"image": )" + img + R"(, "seeds": [[1, 1], [-1, 0]]})", 422, "/seeds/1"},
        {R"({"image": )" + img + R"(, "seeds": [[1, 1]], "width": 9})", 422, "/width"},
        {R"({"image": )" + img + R"(, "seeds": [[1, 1]], "height": 9})", 422, "/height"},
        {R"({"image": )" + img + R"(, "seeds": [[1, 1]], "algorithm": "parity"})", 422,
         "/algorithm"},
    };
    for (const Bad& c : cases) {
        auto r = prepare_fill(parse(c.body), Limits{});
        ASSERT_FALSE(r.has_value()) << c.body.substr(0, 200);
        const Problem& p = r.error();
        EXPECT_EQ(p.status, c.status) << c.body.substr(0, 200) << " -> " << p.to_json().dump();
        ASSERT_FALSE(p.errors.empty()) << c.body.substr(0, 200);
        EXPECT_EQ(p.errors.front().pointer, c.pointer)
            << c.body.substr(0, 200) << " -> " << p.to_json().dump();
    }
}

TEST(FillRequest, PrepareChecksAnUploadedImageWithoutDecodingIt) {
    // A maximal upload (4096 x 4096, the default pixel limit): prepare reads its header only
    // (png_decodes() counts every decode in the process), sets the canvas from it and admits
    // the decoded pixels in its memory estimate; the run decodes it once.
    const Limits limits;
    core::Image8 big(4096, 4096, {255, 255, 255});
    for (int y = 0; y < 4096; ++y) big.set(2048, y, {0, 0, 0});  // a wall
    const std::string text = png_b64(big);
    const json body = {{"image", text}, {"seeds", {{3, 3}}}, {"fill_color", {0, 1, 0}}};
    const std::uint64_t before = png_decodes();
    auto task = prepare_fill(body, limits);
    ASSERT_TRUE(task.has_value()) << task.error().to_json().dump();
    EXPECT_EQ(png_decodes(), before);
    EXPECT_EQ((*task)->pixels(), std::int64_t{4096} * 4096);
    EXPECT_GE((*task)->memory_bytes(), text.size() + std::uint64_t{4096} * 4096 * (16 + 8));
    core::RunControl control;
    auto out = (*task)->run(control);
    ASSERT_TRUE(out.has_value()) << out.error().to_json().dump();
    EXPECT_EQ(png_decodes(), before + 1);
    const auto& img = std::get<ImageOutput>(*out).image;
    EXPECT_EQ(img.at(0, 4095), (Rgb8{0, 255, 0}));      // left of the wall: filled
    EXPECT_EQ(img.at(2048, 7), (Rgb8{0, 0, 0}));        // the wall
    EXPECT_EQ(img.at(4095, 0), (Rgb8{255, 255, 255}));  // right of it: untouched
}

TEST(FillRequest, WhatOnlyThePixelsTellIsA422OfTheRun) {
    // Prepare accepts these (base64 and header are sound); the run decodes the image and
    // refuses them, naming the field as prepare would.
    core::Image8 src(8, 6, {255, 255, 255});
    src.set(1, 1, {0, 0, 0});
    auto png = encode_png(src);
    std::vector<std::uint8_t> cut(png.begin(), png.begin() + std::ptrdiff_t(png.size() - 12));
    struct Case {
        json body;
        std::string pointer;
    };
    const std::vector<Case> cases = {
        {{{"image", base64_encode(png)}, {"seeds", {{2, 2}, {1, 1}}}}, "/seeds/1"},  // on black
        {{{"image", base64_encode(cut)}, {"seeds", {{2, 2}}}}, "/image"},  // no IEND
    };
    for (const Case& c : cases) {
        auto task = prepare_fill(c.body, Limits{});
        ASSERT_TRUE(task.has_value()) << task.error().to_json().dump();
        core::RunControl control;
        auto out = (*task)->run(control);
        ASSERT_FALSE(out.has_value()) << c.pointer;
        EXPECT_EQ(out.error().status, 422);
        ASSERT_FALSE(out.error().errors.empty());
        EXPECT_EQ(out.error().errors.front().pointer, c.pointer) << out.error().to_json().dump();
    }
    // Interior mode: a seed on the boundary colour is allowed (it repaints that region).
    json interior = cases[0].body;
    interior["region"] = "interior";
    EXPECT_EQ(run_ok(interior).at(1, 1), (Rgb8{255, 0, 0}));
}

TEST(FillRequest, VertexShapeAndSeedLimitsAre413) {
    Limits small;
    small.max_vertices = 5;
    small.max_faces = 2;
    const json six = parse(R"({"width": 10, "height": 10,
        "shapes": [{"contours": [[[0, 0], [1, 0], [1, 1]], [[2, 2], [3, 2], [3, 3]]]}]})");
    auto r = prepare_fill(six, small);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().status, 413);
    EXPECT_EQ(r.error().errors.front().pointer, "/shapes");
    const json three = parse(R"({"width": 10, "height": 10,
        "shapes": [{"contours": [[[0, 0]]]}, {"contours": [[[0, 0]]]}, {"contours": [[[0, 0]]]}]})");
    r = prepare_fill(three, small);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().status, 413);
    json seeds = {{"image", png_b64(core::Image8(8, 6, {255, 255, 255}))},
                  {"seeds", {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}}}};
    r = prepare_fill(seeds, small);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().status, 413);
    EXPECT_EQ(r.error().errors.front().pointer, "/seeds");
}

TEST(FillRequest, EveryBadFieldIsListed) {
    auto r = prepare_fill(parse(R"({"width": 0, "height": 10, "algorithm": "x", "bogus": 1})"),
                          Limits{});
    ASSERT_FALSE(r);
    ASSERT_EQ(r.error().errors.size(), 3U);
    EXPECT_EQ(r.error().errors[0].pointer, "/width");
    EXPECT_EQ(r.error().errors[1].pointer, "/algorithm");
    EXPECT_EQ(r.error().errors[2].pointer, "/bogus");
}

TEST(FillRequest, ApiExampleBodyIsAccepted) {
    // the v1 API's example, comments removed: fields that do not apply are accepted and ignored.
    const json body = parse(R"({ "width": 64, "height": 48, "background": [1, 1, 1],
      "algorithm": "parity", "connectivity": 4, "region": "boundary",
      "shapes": [ { "contours": [[[4, 4], [60, 10], [30, 44]]], "color": [1, 0, 0],
                    "outline": [0, 0, 0], "seed": [30, 20] } ],
      "image": null, "seeds": [[10, 10]],
      "fill_color": [1, 0, 0], "boundary_color": [0, 0, 0], "visualize": "result" })");
    const core::Image8 img = run_ok(body);
    EXPECT_EQ(img.at(30, 20), (Rgb8{255, 0, 0}));
    EXPECT_EQ(img.at(0, 47), (Rgb8{255, 255, 255}));
}

}  // namespace
}  // namespace shadelab::api

namespace shadelab::api {
namespace {

/// Replaces the value at a random place of `j` by a random JSON value.
void mutate(json& j, std::mt19937& rng) {
    json* node = &j;
    for (int depth = 0; depth < 6; ++depth) {
        const bool descend = depth == 0 || rng() % 3 != 0;  // never replace the whole body
        if (node->is_object() && !node->empty() && descend) {
            auto it = node->begin();
            std::advance(it, static_cast<long>(rng() % node->size()));
            node = &it.value();
        } else if (node->is_array() && !node->empty() && descend) {
            node = &(*node)[rng() % node->size()];
        } else {
            break;
        }
    }
    switch (rng() % 10) {
        case 0:
            *node = nullptr;
            break;
        case 1:
            *node = -1;
            break;
        case 2:
            *node = 1e308;
            break;
        case 3:
            *node = "x";
            break;
        case 4:
            *node = json::array();
            break;
        case 5:
            *node = json::object();
            break;
        case 6:
            *node =
                json::array({json::array({0, 0}), json::array({1e9, -1e9}), json::array({5, 5})});
            break;
        case 7:
            *node = static_cast<int>(rng() % 70) - 5;
            break;
        case 8:
            *node = true;
            break;
        default:
            if (node->is_object())
                (*node)["extra"] = 1;
            else
                *node = json::object({{"extra", 1}});
            break;
    }
}

TEST(FillRequest, MutatedRequestsNeverCrashOrFailWithoutAPointer) {
    const json seed_body = {
        {"width", 48},
        {"height", 32},
        {"algorithm", "seed"},
        {"connectivity", 8},
        {"region", "boundary"},
        {"visualize", "order"},
        {"seed_method", "stack"},
        {"shapes",
         {{{"contours", {{{2, 2}, {40, 5}, {20, 30}}, {{10, 10}, {14, 10}, {12, 14}}}},
           {"color", {1, 0, 0}},
           {"outline", {0, 0, 0}},
           {"seed", {20, 12}}}}},
        {"fill_color", {0, 1, 0}},
        {"boundary_color", {0, 0, 0}}};
    std::mt19937 rng(4242);
    int ran = 0;
    for (int t = 0; t < 3000; ++t) {
        json body = seed_body;
        if (t % 3 == 0) body["algorithm"] = "parity";
        const int n = 1 + static_cast<int>(rng() % 2);
        for (int k = 0; k < n; ++k) mutate(body, rng);
        auto task = prepare_fill(body, Limits{});
        if (!task) {
            EXPECT_TRUE(task.error().status == 422 || task.error().status == 413) << body.dump();
            EXPECT_FALSE(task.error().errors.empty()) << body.dump();
            continue;
        }
        core::RunControl control;
        auto out = (*task)->run(control);
        ASSERT_TRUE(out.has_value()) << body.dump();
        ++ran;
    }
    EXPECT_GT(ran, 40);  // most mutations are invalid by design
}

TEST(FillRequest, FarVerticesAreClippedNotWalked) {
    // Edges 2e9 pixels long, in both modes: the outline is clipped in closed form.
    for (const char* algorithm : {"parity", "seed"}) {
        json body = parse(R"({"width": 64, "height": 64,
            "shapes": [{"contours": [[[-1e9, -1e9], [1e9, 3], [5, 1e9]]], "color": [0, 0, 1],
                        "outline": [0, 0, 0]}]})");
        body["algorithm"] = algorithm;
        nlohmann::json stats;
        const core::Image8 img = run_ok(body, &stats);
        EXPECT_EQ(img.width, 64);
        EXPECT_GT(stats["pixels_filled"].get<std::int64_t>(), 1000) << algorithm;
    }
}

}  // namespace
}  // namespace shadelab::api
