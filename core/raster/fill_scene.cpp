/// \file
/// The composition of a fill request: which pixels each shape or seed repaints (parity_fill,
/// seed_fill), in what colour, and the optional picture of the fill order. Kept in core so the
/// whole behaviour is tested without JSON.

#include "core/raster/fill_scene.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/raster/outline.h"

namespace shadelab::core {
namespace {

void advance(RunControl* control, double f) {
    if (control != nullptr && f > control->progress()) control->set_progress(f);
}

/// Paints parity spans and optionally records the pixels in fill order.
class PaintSink : public SpanSink {
  public:
    PaintSink(Image8& image, Rgb8 color, std::vector<std::uint32_t>* order)
        : image_(image), color_(color), order_(order) {}
    void span(int y, int x0, int x1) override {
        image_.fill_span(y, x0, x1, color_);
        if (order_ == nullptr) return;
        const auto base = static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(image_.width);
        for (int x = x0; x < x1; ++x) order_->push_back(base + static_cast<std::uint32_t>(x));
    }

  private:
    Image8& image_;
    Rgb8 color_;
    std::vector<std::uint32_t>* order_;
};

void set_pixel(Image8& image, std::uint32_t i, Rgb8 c) {
    std::uint8_t* p = image.rgb.data() + static_cast<std::size_t>(i) * 3;
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
}

void paint_order(const std::vector<std::uint32_t>& order, Image8& image) {
    const std::size_t n = order.size();
    for (std::size_t k = 0; k < n; ++k) {
        const double t = n > 1 ? static_cast<double>(k) / static_cast<double>(n - 1) : 0.0;
        set_pixel(image, order[k], order_ramp(t));
    }
}

void add(FillSceneStats& s, const SeedFillStats& f) {
    s.pixels_filled += f.pixels;
    s.spans += f.spans;
    s.pushes += f.pushes;
    s.largest_stack = std::max(s.largest_stack, f.largest_stack);
}

Result<FillSceneStats> parity_shapes(const FillScene& scene, Image8& out, RunControl* control,
                                     FillObserver* observer) {
    FillSceneStats stats;
    std::vector<std::uint32_t> order;
    std::vector<std::uint32_t>* rec = scene.visualize_order ? &order : nullptr;
    const std::size_t n = scene.shapes.size();
    for (std::size_t k = 0; k < n; ++k) {
        if (control != nullptr && control->canceled())
            return fail(ErrorCode::kCanceled, "canceled");
        const FillShape& shape = scene.shapes[k];
        PaintSink sink(out, shape.color, rec);
        if (observer != nullptr) observer->begin(k, std::nullopt);
        const ParityStats st =
            observer != nullptr
                ? parity_fill(shape.contours, out.width, out.height, sink, *observer)
                : parity_fill(shape.contours, out.width, out.height, sink);
        stats.pixels_filled += st.pixels;
        stats.spans += st.spans;
        stats.edges += st.edges;
        // the v1 API: in parity mode an outline is drawn on top only when the shape gives one.
        if (shape.outline) draw_outline(shape.contours, Connectivity::k8, *shape.outline, out);
        advance(control, static_cast<double>(k + 1) / static_cast<double>(n));
    }
    if (scene.visualize_order) {
        paint_order(order, out);
        // The outlines stay on top of the picture too.
        for (const FillShape& shape : scene.shapes)
            if (shape.outline) draw_outline(shape.contours, Connectivity::k8, *shape.outline, out);
    }
    return stats;
}

Result<FillSceneStats> seed_shapes(const FillScene& scene, Image8& out, RunControl* control,
                                   FillObserver* observer) {
    FillSceneStats stats;
    const Connectivity outline_conn = sealing_outline(scene.seed_options.connectivity);
    // One mask for all shapes: each shape blocks its outline, fills, and then resets exactly the
    // cells it touched, so a scene of many small shapes costs what its shapes cover, not
    // shapes x canvas.
    RegionMask mask(out.width, out.height, RegionMask::kOpen);
    std::vector<std::uint32_t> filled, order;
    const std::size_t n = scene.shapes.size();
    for (std::size_t k = 0; k < n; ++k) {
        if (control != nullptr && control->canceled())
            return fail(ErrorCode::kCanceled, "canceled");
        const FillShape& shape = scene.shapes[k];
        const Rgb8 outline = shape.outline.value_or(Rgb8{0, 0, 0});
        // Draw the outline on the canvas and block it in the mask.
        for_each_outline_pixel(shape.contours, outline_conn, out.width, out.height,
                               [&](int x, int y) {
                                   out.set(x, y, outline);
                                   mask.set(x, y, RegionMask::kBlocked);
                               });
        std::optional<glm::ivec2> seed = shape.seed;
        if (!seed) {
            seed = interior_seed(shape.contours, mask);
            if (seed) ++stats.seeds_chosen;
        }
        filled.clear();
        if (observer != nullptr) observer->begin(k, seed);
        if (seed) {
            Result<SeedFillStats> r =
                scene.region == FillRegion::kBoundary
                    ? seed_fill(mask, *seed, scene.seed_options, control, &filled, observer)
                    // The seed's colour on the canvas as it is now; the mask only marks taken
                    // cells (its blocked outline cells do not matter to a colour region).
                    : seed_fill_colour(out, mask, *seed, scene.seed_options, control, &filled,
                                       observer);
            if (!r) {
                if (r.error().code == ErrorCode::kCanceled) return std::unexpected(r.error());
                // A given seed on this shape's outline (api rejects it in boundary mode): the
                // rule leaves nothing to fill.
                ++stats.shapes_unfilled;
            } else {
                add(stats, *r);
            }
        } else {
            ++stats.shapes_unfilled;
        }
        // Repaint, record, reset.
        for (const std::uint32_t i : filled) {
            set_pixel(out, i, shape.color);
            mask.cells[i] = RegionMask::kOpen;
        }
        if (scene.visualize_order) order.insert(order.end(), filled.begin(), filled.end());
        for_each_outline_pixel(shape.contours, outline_conn, out.width, out.height,
                               [&](int x, int y) { mask.set(x, y, RegionMask::kOpen); });
        advance(control, static_cast<double>(k + 1) / static_cast<double>(n));
    }
    if (scene.visualize_order) paint_order(order, out);
    return stats;
}

Result<FillSceneStats> seed_image(const FillScene& scene, Image8& out, RunControl* control,
                                  FillObserver* observer) {
    FillSceneStats stats;
    const Image8& image = *scene.image;
    std::vector<std::uint32_t> order;
    std::vector<std::uint32_t>* rec = scene.visualize_order ? &order : nullptr;
    RegionMask mask = scene.region == FillRegion::kBoundary
                          ? boundary_region(image, scene.boundary_color)
                          : RegionMask(image.width, image.height, RegionMask::kOpen);
    const std::size_t n = scene.seeds.size();
    for (std::size_t k = 0; k < n; ++k) {
        if (control != nullptr && control->canceled())
            return fail(ErrorCode::kCanceled, "canceled");
        const glm::ivec2 seed = scene.seeds[k];
        if (observer != nullptr) observer->begin(k, seed);
        if (mask.at(seed.x, seed.y) != RegionMask::kOpen) {
            // Already repainted by an earlier seed of this request (or, defensively, boundary).
            ++stats.seeds_skipped;
            continue;
        }
        Result<SeedFillStats> r =
            scene.region == FillRegion::kBoundary
                ? seed_fill(mask, seed, scene.seed_options, control, rec, observer)
                : seed_fill_colour(image, mask, seed, scene.seed_options, control, rec, observer);
        if (!r) return std::unexpected(r.error());
        add(stats, *r);
        advance(control, static_cast<double>(k + 1) / static_cast<double>(n));
    }
    paint_filled(mask, scene.fill_color, out);
    if (scene.visualize_order) paint_order(order, out);
    return stats;
}

}  // namespace

Rgb8 order_ramp(double t) noexcept {
    static constexpr std::array<std::array<double, 3>, 5> kStops{
        {{0, 0, 255}, {0, 255, 255}, {0, 255, 0}, {255, 255, 0}, {255, 0, 0}}};
    t = std::clamp(t, 0.0, 1.0);
    const double s = t * 4.0;
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(s), 3);
    const double f = s - static_cast<double>(i);
    Rgb8 c{};
    for (std::size_t ch = 0; ch < 3; ++ch) {
        const double v = kStops[i][ch] + f * (kStops[i + 1][ch] - kStops[i][ch]);
        c[ch] = static_cast<std::uint8_t>(std::floor(v + 0.5));
    }
    return c;
}

Result<FillSceneStats> fill_scene(const FillScene& scene, Image8& out, RunControl* control,
                                  FillObserver* observer) {
    if (scene.image) {
        out = *scene.image;
        return seed_image(scene, out, control, observer);
    }
    out = Image8(scene.width, scene.height, scene.background);
    return scene.algorithm == FillAlgorithm::kParity ? parity_shapes(scene, out, control, observer)
                                                     : seed_shapes(scene, out, control, observer);
}

}  // namespace shadelab::core
