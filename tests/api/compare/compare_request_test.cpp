#include "api/compare/compare_request.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <random>

#include "api/png_codec.h"

namespace shadelab::api {
namespace {

namespace OIIO = OIIO_NAMESPACE;

using json = nlohmann::json;

constexpr int kW = 32, kH = 24;

/// A parity fill of the rectangle [x0, x0 + 12) x [4, 20) in red on white: pixels i with
/// x0 <= i + 0.5 < x0 + 12, i.e. columns x0 .. x0 + 11 for integer x0, rows 4 .. 19.
json rectangle_fill(int x0) {
    return json{{"width", kW},
                {"height", kH},
                {"background", {1, 1, 1}},
                {"algorithm", "parity"},
                {"shapes", json::array({json{
                               {"contours", json::array({json::array(
                                                {json::array({x0, 4}), json::array({x0 + 12, 4}),
                                                 json::array({x0 + 12, 20}),
                                                 json::array({x0, 20})})})},
                               {"color", {1, 0, 0}}}})}};
}

/// The same rectangle drawn by hand: the oracle for what the reference must be.
core::Image8 rectangle_image(int x0) {
    core::Image8 img(kW, kH, {255, 255, 255});
    for (int y = 4; y < 20; ++y) img.fill_span(y, x0, x0 + 12, {255, 0, 0});
    return img;
}

std::string png64(const core::Image8& img) { return base64_encode(encode_png(img)); }

json compare_body(const json& request, const std::string& candidate, json extra = json::object()) {
    json body = {{"kind", "fill"}, {"request", request}, {"candidate_png_base64", candidate}};
    for (auto it = extra.begin(); it != extra.end(); ++it) body[it.key()] = it.value();
    return body;
}

/// Prepares and runs a compare body; fails the test on any error.
json run_compare(const json& body) {
    auto task = prepare(Kind::kCompare, body, Limits{});
    if (!task) {
        ADD_FAILURE() << task.error().to_json().dump();
        return json();
    }
    core::RunControl control;
    auto out = (*task)->run(control);
    if (!out) {
        ADD_FAILURE() << out.error().to_json().dump();
        return json();
    }
    return std::get<json>(*out);
}

/// The problem prepare answers for a body that must be refused.
Problem refused(const json& body, const Limits& limits = {}) {
    auto task = prepare(Kind::kCompare, body, limits);
    if (task) {
        ADD_FAILURE() << "accepted: " << body.dump().substr(0, 300);
        return {};
    }
    return task.error();
}

/// The problem of a body refused by prepare or, when only its decoded pixels tell, by the run.
Problem refused_or_failed(const json& body) {
    auto task = prepare(Kind::kCompare, body, Limits{});
    if (!task) return task.error();
    core::RunControl control;
    auto out = (*task)->run(control);
    if (out) {
        ADD_FAILURE() << "compared: " << body.dump().substr(0, 300);
        return {};
    }
    return out.error();
}

bool names(const Problem& p, const std::string& pointer) {
    for (const auto& e : p.errors)
        if (e.pointer == pointer) return true;
    return false;
}

core::Image8 decode64(const std::string& text) {
    auto bytes = base64_decode(text);
    EXPECT_TRUE(bytes.has_value());
    auto img = decode_png(*bytes, Limits{}, "/diff");
    EXPECT_TRUE(img.has_value());
    return img ? *img : core::Image8();
}

TEST(CompareRequest, HandDrawnCorrectCandidatePasses) {
    // The candidate is drawn in the test, not by the service: the reference must really be
    // the rendered request for this to pass.
    const json out = run_compare(compare_body(rectangle_fill(8), png64(rectangle_image(8))));
    EXPECT_EQ(out.at("pass"), true);
    EXPECT_EQ(out.at("max_error"), 0.0);
    EXPECT_EQ(out.at("mean_error"), 0.0);
    EXPECT_EQ(out.at("rmse"), 0.0);
    EXPECT_TRUE(out.at("psnr").is_null());
    EXPECT_EQ(out.at("pixels_failed"), 0);
    EXPECT_EQ(out.at("percent_failed"), 0.0);
    const core::Image8 diff = decode64(out.at("diff_png_base64"));
    EXPECT_EQ(diff.width, kW);
    EXPECT_EQ(diff.height, kH);
}

TEST(CompareRequest, BlankCandidateFailsWithTheExpectedFigures) {
    // White everywhere where a 12 x 16 red rectangle was due: 192 of 768 pixels differ by 1.0
    // in G and B. Direct figures: mean = 192*2 / (768*3), rmse = sqrt(192*2 / (768*3)).
    const json out =
        run_compare(compare_body(rectangle_fill(8), png64(core::Image8(kW, kH, {255, 255, 255}))));
    EXPECT_EQ(out.at("pass"), false);
    EXPECT_EQ(out.at("pixels_failed"), 192);
    EXPECT_DOUBLE_EQ(out.at("percent_failed").get<double>(), 25.0);
    EXPECT_DOUBLE_EQ(out.at("max_error").get<double>(), 1.0);
    const double mean = 192.0 * 2 / (768.0 * 3);
    EXPECT_NEAR(out.at("mean_error").get<double>(), mean, 1e-12);
    EXPECT_NEAR(out.at("rmse").get<double>(), std::sqrt(mean), 1e-12);
    EXPECT_NEAR(out.at("psnr").get<double>(), 20 * std::log10(1 / std::sqrt(mean)), 1e-9);
    EXPECT_EQ(out.at("hard_failed"), true);
    EXPECT_EQ(out.at("max_error_pixel"), json::array({8, 4}));  // first in row-major order

    // The heat map: failing pixels are red to white, identical ones dim grey.
    const core::Image8 diff = decode64(out.at("diff_png_base64"));
    EXPECT_EQ(diff.at(10, 10), (core::Rgb8{255, 255, 255}));  // an error of 1.0
    EXPECT_EQ(diff.at(0, 0), (core::Rgb8{63, 63, 63}));       // identical white
}

TEST(CompareRequest, MetricsAgreeWithDirectComputation) {
    std::mt19937 rng(7);
    core::Image8 noisy = rectangle_image(8);
    const core::Image8 reference = noisy;
    for (auto& b : noisy.rgb) b = static_cast<std::uint8_t>(std::clamp(int(b) + int(rng() % 9) - 4, 0, 255));
    const json out = run_compare(compare_body(rectangle_fill(8), png64(noisy)));
    double sum = 0, sum_sq = 0, max_e = 0;
    int failed = 0;
    for (int y = 0; y < kH; ++y) {
        for (int x = 0; x < kW; ++x) {
            double pixel_max = 0;
            for (int c = 0; c < 3; ++c) {
                const double e = std::abs(reference.at(x, y)[c] - noisy.at(x, y)[c]) / 255.0;
                sum += e;
                sum_sq += e * e;
                pixel_max = std::max(pixel_max, e);
            }
            max_e = std::max(max_e, pixel_max);
            if (pixel_max > 0.02) ++failed;
        }
    }
    const double n = 3.0 * kW * kH;
    EXPECT_NEAR(out.at("max_error").get<double>(), max_e, 1e-12);
    EXPECT_NEAR(out.at("mean_error").get<double>(), sum / n, 1e-12);
    EXPECT_NEAR(out.at("rmse").get<double>(), std::sqrt(sum_sq / n), 1e-12);
    EXPECT_EQ(out.at("pixels_failed"), 0);  // +-4/255 stays within 0.02
    EXPECT_EQ(failed, 0);
    EXPECT_EQ(out.at("pass"), true);

    // A stricter threshold makes them fail (and the verdict with them).
    const json strict =
        run_compare(compare_body(rectangle_fill(8), png64(noisy), {{"threshold", 0.01}}));
    int failed_strict = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c)
                if (std::abs(reference.at(x, y)[c] - noisy.at(x, y)[c]) / 255.0 > 0.01) {
                    ++failed_strict;
                    break;
                }
    EXPECT_EQ(strict.at("pixels_failed"), failed_strict);
    EXPECT_EQ(strict.at("pass"), false);
    EXPECT_EQ(strict.at("threshold"), 0.01);
}

TEST(CompareRequest, ShiftedEdgePassesOnlyWithAliasingTolerance) {
    // The rectangle one pixel to the right: columns 8 and 20 differ on 16 rows (32 of 768
    // pixels, 4.2 %, each by a full 1.0).
    const std::string shifted = png64(rectangle_image(9));
    const json strict = run_compare(compare_body(rectangle_fill(8), shifted));
    EXPECT_EQ(strict.at("pass"), false);
    EXPECT_EQ(strict.at("pixels_failed"), 32);
    const json loose =
        run_compare(compare_body(rectangle_fill(8), shifted, {{"aliasing_tolerance", true}}));
    EXPECT_EQ(loose.at("pass"), true);
    EXPECT_EQ(loose.at("pixels_failed"), 0);
    EXPECT_EQ(loose.at("pixels_forgiven"), 32);
    EXPECT_EQ(loose.at("max_error"), 1.0);  // error figures stay pixel to pixel
    // A shift by two pixels is not aliasing.
    const json two = run_compare(
        compare_body(rectangle_fill(8), png64(rectangle_image(10)), {{"aliasing_tolerance", true}}));
    EXPECT_EQ(two.at("pass"), false);
}

TEST(CompareRequest, FailPercentAndHardFailApply) {
    // 3 pixels off by 0.6: 0.39 % of 768 pixels, so within fail_percent 0.5, but over hard_fail.
    core::Image8 candidate = rectangle_image(8);
    for (int x = 0; x < 3; ++x) candidate.set(x, 0, {255, 102, 255});
    const std::string c64 = png64(candidate);
    const json hard = run_compare(compare_body(rectangle_fill(8), c64));
    EXPECT_EQ(hard.at("pixels_failed"), 3);
    EXPECT_EQ(hard.at("hard_failed"), true);
    EXPECT_EQ(hard.at("pass"), false);
    const json lenient = run_compare(compare_body(rectangle_fill(8), c64, {{"hard_fail", 0.7}}));
    EXPECT_EQ(lenient.at("pass"), true);
    const json strict = run_compare(
        compare_body(rectangle_fill(8), c64, {{"hard_fail", 0.7}, {"fail_percent", 0.3}}));
    EXPECT_EQ(strict.at("pass"), false);
}

TEST(CompareRequest, AlphaIsIgnored) {
    // An RGBA PNG with the right colours and arbitrary alpha compares equal.
    const core::Image8 rgb = rectangle_image(8);
    std::vector<std::uint8_t> rgba;
    for (std::size_t i = 0; i < rgb.rgb.size(); i += 3) {
        rgba.insert(rgba.end(), {rgb.rgb[i], rgb.rgb[i + 1], rgb.rgb[i + 2],
                                 static_cast<std::uint8_t>(i % 256)});
    }
    std::vector<unsigned char> buffer;
    OIIO::Filesystem::IOVecOutput proxy(buffer);
    auto out = OIIO::ImageOutput::create("png");
    ASSERT_TRUE(out);
    out->set_ioproxy(&proxy);
    ASSERT_TRUE(out->open("a.png", OIIO::ImageSpec(kW, kH, 4, OIIO::TypeDesc::UINT8)));
    out->write_image(OIIO::TypeDesc::UINT8, rgba.data());
    out->close();
    const std::vector<std::uint8_t> png(buffer.begin(), buffer.end());
    const json result = run_compare(compare_body(rectangle_fill(8), base64_encode(png)));
    EXPECT_EQ(result.at("pass"), true);
    EXPECT_EQ(result.at("max_error"), 0.0);
}

TEST(CompareRequest, WrongSizeIs422BeforeRunning) {
    const Problem p = refused(compare_body(rectangle_fill(8), png64(core::Image8(kW - 1, kH))));
    EXPECT_EQ(p.status, 422);
    EXPECT_TRUE(names(p, "/candidate_png_base64")) << p.to_json().dump();
    EXPECT_NE(p.detail.find("31x24"), std::string::npos) << p.detail;
    EXPECT_NE(p.detail.find("32x24"), std::string::npos) << p.detail;
    EXPECT_EQ(p.detail.rfind("/candidate_png_base64: ", 0), 0u) << p.detail;
    // Same pixel count, other shape.
    const Problem t = refused(compare_body(rectangle_fill(8), png64(core::Image8(kH, kW))));
    EXPECT_EQ(t.status, 422);
    EXPECT_TRUE(names(t, "/candidate_png_base64"));
}

TEST(CompareRequest, BrokenCandidatesAre422) {
    auto png = encode_png(rectangle_image(8));
    std::vector<std::uint8_t> truncated(png.begin(), png.begin() + std::ptrdiff_t(png.size() / 2));
    std::vector<std::uint8_t> garbage = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
    std::vector<std::uint8_t> flipped = png;
    flipped[flipped.size() / 2] ^= 0xFF;  // a corrupt IDAT: the zlib stream or CRC breaks
    for (const std::string& text :
         {base64_encode(truncated), base64_encode(garbage), base64_encode(flipped),
          std::string("not base64 at all!"), std::string(""),
          "data:image/png;base64," + base64_encode(png)}) {
        const Problem p = refused_or_failed(compare_body(rectangle_fill(8), text));
        EXPECT_EQ(p.status, 422) << text.substr(0, 40);
        EXPECT_TRUE(names(p, "/candidate_png_base64")) << p.to_json().dump();
    }
    json body = compare_body(rectangle_fill(8), "");
    body["candidate_png_base64"] = 42;
    EXPECT_TRUE(names(refused(body), "/candidate_png_base64"));
}

TEST(CompareRequest, MangledCandidatesAreRefusedOrCompared) {
    // Random truncations and byte flips of a valid candidate: each is a 422 naming the
    // candidate, or (when the damage is in an ancillary spot) a PNG that compares; never a
    // crash, a hang, or a leak (run under ASan).
    const auto png = encode_png(rectangle_image(8));
    std::mt19937 rng(11);
    for (int trial = 0; trial < 300; ++trial) {
        std::vector<std::uint8_t> bytes = png;
        if (trial % 3 == 0) {
            bytes.resize(rng() % bytes.size());
        } else {
            for (int k = 0; k < 1 + trial % 4; ++k)
                bytes[rng() % bytes.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
        }
        auto task = prepare(Kind::kCompare, compare_body(rectangle_fill(8), base64_encode(bytes)),
                            Limits{});
        if (!task) {
            EXPECT_TRUE(task.error().status == 422 || task.error().status == 413)
                << task.error().to_json().dump();
            EXPECT_TRUE(names(task.error(), "/candidate_png_base64"));
            continue;
        }
        // The header passed; the pixels are decoded by the run, which may refuse them.
        core::RunControl control;
        auto out = (*task)->run(control);
        if (!out) {
            EXPECT_EQ(out.error().status, 422) << out.error().to_json().dump();
            EXPECT_TRUE(names(out.error(), "/candidate_png_base64"));
        }
    }
}

TEST(CompareRequest, PrepareOfAMaximalCandidateDecodesNothing) {
    // A 4096 x 4096 candidate (the default pixel limit) against a 4096 x 4096 fill: prepare
    // checks the candidate's base64 and header and the sizes, but decodes no PNG (png_decodes()
    // counts every decode in the process), and its memory estimate holds the pixels the run
    // will decode.
    const std::string candidate = png64(core::Image8(4096, 4096, {255, 255, 255}));
    json fill = {{"width", 4096}, {"height", 4096}, {"background", {1, 1, 1}}};
    const std::uint64_t before = png_decodes();
    auto task = prepare(Kind::kCompare, compare_body(fill, candidate), Limits{});
    ASSERT_TRUE(task.has_value()) << task.error().to_json().dump();
    EXPECT_EQ(png_decodes(), before);
    EXPECT_GE((*task)->memory_bytes(), candidate.size() + std::uint64_t{4096} * 4096 * (12 + 8));
    // A wrong size is still known from the header alone.
    fill["width"] = 4095;
    const Problem p = refused(compare_body(fill, candidate));
    EXPECT_EQ(p.status, 422);
    EXPECT_NE(p.detail.find("4096x4096"), std::string::npos) << p.detail;
    EXPECT_EQ(png_decodes(), before);
    // A bad character after the header is found without decoding: the whole text is checked.
    const Problem q = refused(compare_body(rectangle_fill(8), png64(rectangle_image(8)) + "*"));
    EXPECT_TRUE(names(q, "/candidate_png_base64"));
    EXPECT_EQ(png_decodes(), before);
    // The run decodes the candidate once and compares it.
    const json out = run_compare(compare_body(rectangle_fill(8), png64(rectangle_image(8))));
    EXPECT_EQ(png_decodes(), before + 1);
    EXPECT_EQ(out.value("pass", false), true);
}

TEST(CompareRequest, DecompressionBombIsRefusedFromItsHeader) {
    // An 8x8 PNG whose IHDR claims 100000 x 100000: refused (413) before any pixel is inflated.
    auto png = encode_png(core::Image8(8, 8));
    auto put32 = [&](std::size_t off, std::uint32_t v) {
        for (int k = 0; k < 4; ++k) png[off + std::size_t(k)] = std::uint8_t(v >> (24 - 8 * k));
    };
    put32(16, 100000);
    put32(20, 100000);
    const Problem p = refused(compare_body(rectangle_fill(8), base64_encode(png)));
    EXPECT_EQ(p.status, 413);
    EXPECT_TRUE(names(p, "/candidate_png_base64"));
    // Under a lowered limit an honest 32x24 candidate is over it too.
    Limits small;
    small.max_pixels = 100;
    const Problem q = refused(compare_body(rectangle_fill(8), png64(rectangle_image(8))), small);
    EXPECT_EQ(q.status, 413);
}

TEST(CompareRequest, InnerRequestErrorsPointUnderRequest) {
    json bad = rectangle_fill(8);
    bad["width"] = -5;
    bad["shadng"] = "phong";
    const Problem p = refused(compare_body(bad, png64(rectangle_image(8))));
    EXPECT_EQ(p.status, 422);
    EXPECT_TRUE(names(p, "/request/width")) << p.to_json().dump();
    EXPECT_TRUE(names(p, "/request/shadng")) << p.to_json().dump();
    EXPECT_EQ(p.detail.rfind("/request/", 0), 0u) << p.detail;
    json huge = rectangle_fill(8);
    huge["width"] = 100000;  // over the limits: the inner 413 stays a 413
    const Problem big = refused(compare_body(huge, png64(rectangle_image(8))));
    EXPECT_EQ(big.status, 413) << big.to_json().dump();
    EXPECT_TRUE(names(big, "/request/width")) << big.to_json().dump();
    const Problem q = refused(compare_body(json::array(), png64(rectangle_image(8))));
    EXPECT_TRUE(names(q, "/request")) << q.to_json().dump();
}

TEST(CompareRequest, TopLevelFieldsAreValidated) {
    const std::string good = png64(rectangle_image(8));
    struct Case {
        json extra;
        std::string pointer;
    };
    const Case cases[] = {
        {{{"treshold", 0.1}}, "/treshold"},
        {{{"threshold", 1.5}}, "/threshold"},
        {{{"threshold", "0.1"}}, "/threshold"},
        {{{"fail_percent", -1}}, "/fail_percent"},
        {{{"fail_percent", 100.5}}, "/fail_percent"},
        {{{"hard_fail", 2}}, "/hard_fail"},
        {{{"aliasing_tolerance", 1}}, "/aliasing_tolerance"},
        {{{"kind", "transform"}}, "/kind"},
        {{{"kind", nullptr}}, "/kind"},
    };
    for (const Case& c : cases) {
        const Problem p = refused(compare_body(rectangle_fill(8), good, c.extra));
        EXPECT_EQ(p.status, 422) << c.pointer;
        EXPECT_TRUE(names(p, c.pointer)) << c.pointer << ": " << p.to_json().dump();
    }
    const Problem missing = refused(json{{"kind", "fill"}});
    EXPECT_TRUE(names(missing, "/request"));
    EXPECT_TRUE(names(missing, "/candidate_png_base64"));
    EXPECT_EQ(refused(json::array()).status, 422);
}

json sphere_scene(const std::string& shading) {
    return json{{"width", 64},
                {"height", 64},
                {"background", {0, 0, 0}},
                {"camera", {{"projection", "perspective"},
                            {"eye", {0, 0, 4}},
                            {"target", {0, 0, 0}},
                            {"up", {0, 1, 0}},
                            {"fov_y_deg", 40}}},
                {"ambient", {0.1, 0.1, 0.1}},
                {"lights", json::array({json{{"type", "point"},
                                             {"position", {3, 3, 5}},
                                             {"intensity", {1, 1, 1}}}})},
                {"materials",
                 {{"shiny", {{"ka", {1, 1, 1}}, {"kd", {0.7, 0.2, 0.2}}, {"ks", 0.6},
                             {"shininess", 40}}}}},
                {"objects", json::array({json{{"type", "sphere"},
                                              {"center", {0, 0, 0}},
                                              {"radius", 1},
                                              {"segments", 16},
                                              {"material", "shiny"}}})},
                {"shading", shading}};
}

core::Image8 render(const json& request) {
    auto task = prepare(Kind::kRender, request, Limits{});
    if (!task) {
        ADD_FAILURE() << task.error().to_json().dump();
        return {};
    }
    core::RunControl control;
    auto out = (*task)->run(control);
    if (!out) {
        ADD_FAILURE() << out.error().to_json().dump();
        return {};
    }
    return std::get<ImageOutput>(*out).image;
}

TEST(CompareRequest, FlatShadedCandidateFailsAgainstPhongReference) {
    const json phong = sphere_scene("phong");
    auto body = [&](const core::Image8& candidate) {
        return json{{"kind", "render"}, {"request", phong}, {"candidate_png_base64", png64(candidate)}};
    };
    const json same = run_compare(body(render(phong)));
    EXPECT_EQ(same.at("pass"), true);
    EXPECT_EQ(same.at("max_error"), 0.0);
    const json flat = run_compare(body(render(sphere_scene("flat"))));
    EXPECT_EQ(flat.at("pass"), false);
    EXPECT_GT(flat.at("percent_failed").get<double>(), 0.5);
    const json gouraud = run_compare(body(render(sphere_scene("gouraud"))));
    EXPECT_EQ(gouraud.at("pass"), false);
}

TEST(CompareRequest, CanceledRunIs409) {
    auto task = prepare(Kind::kCompare, compare_body(rectangle_fill(8), png64(rectangle_image(8))),
                        Limits{});
    ASSERT_TRUE(task.has_value());
    core::RunControl control;
    control.request_cancel();
    auto out = (*task)->run(control);
    ASSERT_FALSE(out.has_value());
    EXPECT_EQ(out.error().status, 409);
}

TEST(CompareRequest, SameRequestSameAnswer) {
    const json body = compare_body(rectangle_fill(8), png64(rectangle_image(9)));
    auto task = prepare(Kind::kCompare, body, Limits{});
    ASSERT_TRUE(task.has_value());
    EXPECT_EQ((*task)->pixels(), kW * kH);
    core::RunControl c1, c2;
    auto a = (*task)->run(c1), b = (*task)->run(c2);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(std::get<json>(*a).dump(), std::get<json>(*b).dump());
    EXPECT_EQ(std::get<json>(*a).dump(), run_compare(body).dump());
}

}  // namespace
}  // namespace shadelab::api
