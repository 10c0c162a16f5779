// Golden images of the lecture's pictures (examples/render/): each request is rendered through
// api::prepare + Task::run and compared with its committed PNG by OpenImageIO's
// ImageBufAlgo::compare with explicit thresholds. The two plots (cos^n(φ) and the Mach band
// intensity profile) are drawn here with core's parity fill: this file is their generator.
//
// Regenerate (and review the images) with SHADELAB_UPDATE_GOLDENS=1; on a failure the actual
// image and the difference are written to <build>/golden/render/.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include "api/json_parse.h"
#include "api/operation.h"
#include "api/png_codec.h"
#include "core/raster/parity_fill.h"
#include "core/raster/span_sink.h"

namespace shadelab {
namespace {

namespace fs = std::filesystem;
OIIO_NAMESPACE_USING

/// A channel may differ by 2/255 (libm differences between machines); at most 0.1 % of the
/// pixels may differ by more, none by more than 0.1.
constexpr float kFailThreshold = 2.5f / 255.0f;
constexpr float kWarnThreshold = 1.5f / 255.0f;
constexpr double kMaxFailFraction = 0.001;
constexpr double kHardMax = 0.1;

const fs::path kExamples = fs::path(SHADELAB_SOURCE_DIR) / "examples" / "render";

bool updating() {
    const char* v = std::getenv("SHADELAB_UPDATE_GOLDENS");
    return v != nullptr && std::string(v) == "1";
}

ImageBuf wrap(const core::Image8& image) {
    ImageSpec spec(image.width, image.height, 3, TypeDesc::UINT8);
    ImageBuf buf(spec);
    buf.set_pixels(ROI::All(), TypeDesc::UINT8, image.rgb.data());
    return buf;
}

void write_png(const fs::path& path, const core::Image8& image) {
    fs::create_directories(path.parent_path());
    const auto bytes = api::encode_png(image);
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

/// Compares `actual` with examples/render/<name>.png (or rewrites it when updating).
void expect_golden(const std::string& name, const core::Image8& actual) {
    const fs::path golden = kExamples / (name + ".png");
    if (updating()) {
        write_png(golden, actual);
        GTEST_SKIP() << "updated " << golden;
    }
    ASSERT_TRUE(fs::exists(golden)) << golden << " (run with SHADELAB_UPDATE_GOLDENS=1)";
    ImageBuf expected(golden.string());
    ASSERT_TRUE(expected.read(0, 0, true, TypeDesc::UINT8)) << expected.geterror();
    ASSERT_EQ(expected.spec().width, actual.width);
    ASSERT_EQ(expected.spec().height, actual.height);
    ImageBuf got = wrap(actual);
    const auto cmp = ImageBufAlgo::compare(got, expected, kFailThreshold, kWarnThreshold,
                                           ROI(0, actual.width, 0, actual.height, 0, 1, 0, 3));
    const double pixels = static_cast<double>(actual.width) * actual.height;
    const bool ok = cmp.error == false && static_cast<double>(cmp.nfail) <= kMaxFailFraction * pixels &&
                    cmp.maxerror <= kHardMax;
    if (!ok) {
        const fs::path out = fs::path(SHADELAB_BINARY_DIR) / "golden" / "render";
        write_png(out / (name + "_actual.png"), actual);
        ImageBuf diff = ImageBufAlgo::absdiff(got, expected);
        diff = ImageBufAlgo::mul(diff, 8.0f);
        fs::create_directories(out);
        diff.write((out / (name + "_diff.png")).string());
    }
    EXPECT_TRUE(ok) << name << ": " << cmp.nfail << " pixels over " << kFailThreshold
                    << ", max error " << cmp.maxerror << " at (" << cmp.maxx << ", " << cmp.maxy
                    << "), PSNR " << cmp.PSNR;
}

core::Image8 render_example(const std::string& name) {
    std::ifstream in(kExamples / (name + ".json"), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    auto body = api::parse_json_strict(text);
    EXPECT_TRUE(body.has_value()) << name;
    if (!body) return {};
    auto task = api::prepare(api::Kind::kRender, *body, api::Limits{});
    EXPECT_TRUE(task.has_value()) << name << ": " << (task ? "" : task.error().to_json().dump());
    if (!task) return {};
    core::RunControl control;
    auto out = (*task)->run(control);
    EXPECT_TRUE(out.has_value());
    if (!out) return {};
    return std::get<api::ImageOutput>(*out).image;
}

class RenderExample : public ::testing::TestWithParam<const char*> {};

TEST_P(RenderExample, MatchesItsGoldenImage) {
    const std::string name = GetParam();
    const core::Image8 image = render_example(name);
    ASSERT_GT(image.width, 0);
    expect_golden(name, image);
}

INSTANTIATE_TEST_SUITE_P(
    Lecture, RenderExample,
    ::testing::Values("sphere_flat", "sphere_gouraud", "sphere_phong", "mach_bands",
                      "specular_n1", "specular_n10", "specular_n50", "specular_n200", "w_mirror",
                      "w_shiny", "w_dull", "attenuation_off_perspective",
                      "attenuation_on_perspective", "attenuation_off_parallel",
                      "attenuation_on_parallel"));

// ---- Plots, drawn with the parity fill -------------------------------------------------------

class Paint final : public core::SpanSink {
public:
    Paint(core::Image8& image, core::Rgb8 color) : image_(image), color_(color) {}
    void span(int y, int x0, int x1) override { image_.fill_span(y, x0, x1, color_); }

private:
    core::Image8& image_;
    core::Rgb8 color_;
};

void fill_polygon(core::Image8& image, const core::Contour& polygon, core::Rgb8 color) {
    Paint paint(image, color);
    core::parity_fill(std::span<const core::Contour>(&polygon, 1), image.width, image.height, paint);
}

void rect(core::Image8& image, double x0, double y0, double x1, double y1, core::Rgb8 color) {
    fill_polygon(image, {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, color);
}

/// A polyline of `thickness` pixels: one quad per segment.
void polyline(core::Image8& image, const std::vector<glm::dvec2>& points, double thickness,
              core::Rgb8 color) {
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        const glm::dvec2 a = points[i], b = points[i + 1];
        glm::dvec2 d = b - a;
        const double len = std::sqrt(d.x * d.x + d.y * d.y);
        if (len == 0) continue;
        const glm::dvec2 n = glm::dvec2(-d.y, d.x) * (0.5 * thickness / len);
        const glm::dvec2 e = d * (0.5 * thickness / len);  // overlap at the joints
        fill_polygon(image, {a - e + n, b + e + n, b + e - n, a - e - n}, color);
    }
}

/// Plot frame: axes in grey, ticks every `ticks` of the x range.
struct Plot {
    double left = 24, right, top = 12, bottom;
    double x_lo, x_hi, y_lo, y_hi;
    [[nodiscard]] glm::dvec2 at(double x, double y) const {
        return {left + (x - x_lo) / (x_hi - x_lo) * (right - left),
                bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - top)};
    }
};

void axes(core::Image8& image, const Plot& p, int x_ticks) {
    rect(image, p.left - 1, p.top, p.left + 1, p.bottom + 1, {90, 90, 90});
    rect(image, p.left - 1, p.bottom - 1, p.right, p.bottom + 1, {90, 90, 90});
    for (int i = 0; i <= x_ticks; ++i) {
        const double x = p.left + (p.right - p.left) * i / x_ticks;
        rect(image, x - 0.5, p.bottom + 1, x + 0.5, p.bottom + 5, {90, 90, 90});
    }
    for (double y : {0.25, 0.5, 0.75, 1.0}) {
        const glm::dvec2 q = p.at(p.x_lo, y);
        rect(image, p.left - 5, q.y - 0.5, p.left - 1, q.y + 0.5, {90, 90, 90});
    }
}

TEST(RenderPlots, CosPowerNOfPhi) {
    // cos^n(φ) for φ in [−90°, 90°], n = 1, 5, 10, 50, 200: the lecture's figure of how the
    // specular exponent narrows the highlight.
    core::Image8 image(256, 192, {255, 255, 255});
    const Plot p{24, 248, 12, 176, -90, 90, 0, 1.05};
    axes(image, p, 6);
    const struct {
        double n;
        core::Rgb8 color;
    } curves[] = {{1, {31, 119, 180}}, {5, {44, 160, 44}}, {10, {255, 127, 14}},
                  {50, {214, 39, 40}}, {200, {148, 103, 189}}};
    for (const auto& c : curves) {
        std::vector<glm::dvec2> points;
        for (int i = 0; i <= 360; ++i) {
            const double phi_deg = -90.0 + 180.0 * i / 360;
            const double v = std::pow(std::cos(phi_deg * std::numbers::pi / 180.0), c.n);
            points.push_back(p.at(phi_deg, std::max(0.0, v)));
        }
        polyline(image, points, 2.0, c.color);
    }
    expect_golden("cos_n_plot", image);
}

TEST(RenderPlots, MachBandIntensityProfile) {
    // The intensities across the flat-shaded strips of mach_bands.json along its middle row: a
    // staircase, each strip one constant value. The bright and dark bands the eye sees at each
    // step (the Mach effect) are not in the data.
    const core::Image8 bands = render_example("mach_bands");
    ASSERT_EQ(bands.width, 256);
    const int row = bands.height / 2;
    // The profile is a staircase: each strip's pixels are one value (flat shading).
    int steps = 0;
    for (int x = 1; x < bands.width; ++x) steps += bands.at(x, row)[0] != bands.at(x - 1, row)[0];
    EXPECT_GE(steps, 9);   // 10 strips
    EXPECT_LE(steps, 11);  // and the background edges
    core::Image8 image(256, 160, {255, 255, 255});
    // The strips themselves across the top, then the plot of their intensity.
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 256; ++x) image.set(x, y, bands.at(x, row));
    const Plot p{0, 256, 48, 156, 0, 256, 0, 255};
    std::vector<glm::dvec2> points;
    for (int x = 0; x < bands.width; ++x) {
        points.push_back(p.at(x, bands.at(x, row)[0]));
        points.push_back(p.at(x + 1, bands.at(x, row)[0]));
    }
    polyline(image, points, 2.0, {214, 39, 40});
    expect_golden("mach_bands_profile", image);
}

}  // namespace
}  // namespace shadelab
