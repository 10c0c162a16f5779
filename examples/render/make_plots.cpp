// Draws the two plots of the lecture's pictures that are not renders, into a folder given on the
// command line (the README's are in examples/render/; scripts/make-plots.sh runs this there):
//
//   cos_n_plot.png          cos^n(φ) for φ in [−90°, 90°], n = 1, 5, 10, 50, 200: how the
//                           specular exponent narrows the highlight;
//   mach_bands_profile.png  the strips of mach_bands.json (rendered through api::prepare, as
//                           POST /v1/render does) and a plot of their intensity along the middle
//                           row: a staircase, so the light and dark bands the eye sees at each step
//                           are not in the data.
//
// Lines are quads filled by core's parity fill. Usage: make_plots OUTPUT_DIR [MACH_BANDS_JSON]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include "api/json_parse.h"
#include "api/operation.h"
#include "api/png_codec.h"
#include "core/raster/parity_fill.h"
#include "core/raster/span_sink.h"

namespace {

using namespace shadelab;
namespace fs = std::filesystem;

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

/// A polyline of `thickness` pixels: one quad per segment, overlapping at the joints.
void polyline(core::Image8& image, const std::vector<glm::dvec2>& points, double thickness,
              core::Rgb8 color) {
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        const glm::dvec2 a = points[i], b = points[i + 1];
        const glm::dvec2 d = b - a;
        const double len = std::sqrt(d.x * d.x + d.y * d.y);
        if (len == 0) continue;
        const glm::dvec2 n = glm::dvec2(-d.y, d.x) * (0.5 * thickness / len);
        const glm::dvec2 e = d * (0.5 * thickness / len);
        fill_polygon(image, {a - e + n, b + e + n, b + e - n, a - e - n}, color);
    }
}

/// A plot's frame: data (x, y) in [x_lo, x_hi] x [y_lo, y_hi] to pixels.
struct Plot {
    double left, right, top, bottom;
    double x_lo, x_hi, y_lo, y_hi;
    [[nodiscard]] glm::dvec2 at(double x, double y) const {
        return {left + (x - x_lo) / (x_hi - x_lo) * (right - left),
                bottom - (y - y_lo) / (y_hi - y_lo) * (bottom - top)};
    }
};

/// Axes in grey, `x_ticks` ticks along x, four along y (0.25 .. 1).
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

core::Image8 cos_n_plot() {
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
    return image;
}

core::Image8 mach_bands_profile(const core::Image8& bands) {
    const int row = bands.height / 2;
    core::Image8 image(bands.width, 160, {255, 255, 255});
    // The strips themselves across the top, then the plot of their intensity (red channel).
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < bands.width; ++x) image.set(x, y, bands.at(x, row));
    const Plot p{0, double(bands.width), 48, 156, 0, double(bands.width), 0, 255};
    std::vector<glm::dvec2> points;
    for (int x = 0; x < bands.width; ++x) {
        points.push_back(p.at(x, bands.at(x, row)[0]));
        points.push_back(p.at(x + 1, bands.at(x, row)[0]));
    }
    polyline(image, points, 2.0, {214, 39, 40});
    return image;
}

bool write_png(const fs::path& path, const core::Image8& image) {
    const auto bytes = api::encode_png(image);
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) return false;
    std::printf("wrote %s (%zu bytes)\n", path.string().c_str(), bytes.size());
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || argc > 3) {
        std::fprintf(stderr, "usage: %s OUTPUT_DIR [MACH_BANDS_JSON]\n", argv[0]);
        return 2;
    }
    const fs::path out = argv[1];
    const fs::path request = argc == 3 ? fs::path(argv[2]) : out / "mach_bands.json";

    std::ifstream in(request, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    auto body = api::parse_json_strict(text);
    if (!body) {
        std::fprintf(stderr, "%s: not a JSON request\n", request.string().c_str());
        return 1;
    }
    auto task = api::prepare(api::Kind::kRender, *body, api::Limits{});
    if (!task) {
        std::fprintf(stderr, "%s: %s\n", request.string().c_str(),
                     task.error().to_json().dump().c_str());
        return 1;
    }
    core::RunControl control;
    auto result = (*task)->run(control);
    if (!result || !std::holds_alternative<api::ImageOutput>(*result)) {
        std::fprintf(stderr, "%s: the render failed\n", request.string().c_str());
        return 1;
    }
    const core::Image8& bands = std::get<api::ImageOutput>(*result).image;
    const bool ok = write_png(out / "cos_n_plot.png", cos_n_plot()) &&
                    write_png(out / "mach_bands_profile.png", mach_bands_profile(bands));
    return ok ? 0 : 1;
}
