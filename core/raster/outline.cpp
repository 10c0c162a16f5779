/// \file
/// Outlines for seed fills. The outline must seal the region for the fill's connectivity: a
/// 4-connected fill cannot cross an 8-connected (Bresenham) closed curve, an 8-connected fill
/// cannot cross a 4-connected one (it has no diagonal gaps). sealing_outline() picks the pair.

#include "core/raster/outline.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace shadelab::core {

Pixel64 vertex_pixel(glm::dvec2 v) noexcept {
    constexpr double kLimit = 1125899906842624.0;  // 2^50
    auto one = [](double c) -> std::int64_t {
        if (!std::isfinite(c)) return 0;
        const double f = std::floor(c);
        if (f > kLimit) return static_cast<std::int64_t>(kLimit);
        if (f < -kLimit) return -static_cast<std::int64_t>(kLimit);
        return static_cast<std::int64_t>(f);
    };
    return Pixel64{one(v.x), one(v.y)};
}

bool outline_contains(std::span<const Contour> contours, Connectivity conn, Pixel64 p) {
    for (const Contour& c : contours) {
        const std::size_t n = c.size();
        for (std::size_t k = 0; k < n; ++k)
            if (line_contains(vertex_pixel(c[k]), vertex_pixel(c[(k + 1) % n]), conn, p))
                return true;
    }
    return false;
}

RegionMask outline_region(std::span<const Contour> contours, Connectivity conn, int width,
                          int height) {
    RegionMask mask(width, height, RegionMask::kOpen);
    for_each_outline_pixel(contours, conn, width, height,
                           [&mask](int x, int y) { mask.set(x, y, RegionMask::kBlocked); });
    return mask;
}

void draw_outline(std::span<const Contour> contours, Connectivity conn, Rgb8 color, Image8& image) {
    for_each_outline_pixel(contours, conn, image.width, image.height,
                           [&image, color](int x, int y) { image.set(x, y, color); });
}

namespace {

/// Records parity spans.
class CollectSink : public SpanSink {
  public:
    void span(int y, int x0, int x1) override { spans.push_back({y, x0, x1}); }
    struct Span {
        int y, x0, x1;
    };
    std::vector<Span> spans;
};

/// Intersects the parity spans of the traced polygon with those of the given one (both arrive
/// in row, then x order) and keeps the longest run of open mask pixels.
class LongestRunSink : public SpanSink {
  public:
    LongestRunSink(const RegionMask& mask, const std::vector<CollectSink::Span>& given)
        : mask_(mask), given_(given) {}
    void span(int y, int x0, int x1) override {
        while (next_ < given_.size() && given_[next_].y < y) ++next_;
        for (std::size_t i = next_; i < given_.size() && given_[i].y == y; ++i) {
            const int lo = std::max(x0, given_[i].x0), hi = std::min(x1, given_[i].x1);
            int run = 0;
            for (int x = lo; x < hi; ++x) {
                run = mask_.at(x, y) == RegionMask::kOpen ? run + 1 : 0;
                if (run > best_) {
                    best_ = run;
                    best_row_ = y;
                    best_end_ = x + 1;
                }
            }
        }
    }
    [[nodiscard]] std::optional<glm::ivec2> seed() const {
        if (best_ == 0) return std::nullopt;
        return glm::ivec2{best_end_ - best_ + (best_ - 1) / 2, best_row_};
    }

  private:
    const RegionMask& mask_;
    const std::vector<CollectSink::Span>& given_;
    std::size_t next_ = 0;
    int best_ = 0, best_row_ = 0, best_end_ = 0;
};

}  // namespace

std::optional<glm::ivec2> interior_seed(std::span<const Contour> contours, const RegionMask& mask) {
    // The outline joins vertex *pixels*, so it traces the polygon through their centres
    // (floor(v) + 0.5), which may be up to a pixel off the given one: a pixel inside the given
    // polygon near its boundary can lie outside the traced one, on the far side of the outline.
    // A seed must be inside both.
    CollectSink given;
    parity_fill(contours, mask.width, mask.height, given);
    std::vector<Contour> traced(contours.begin(), contours.end());
    for (Contour& c : traced)
        for (glm::dvec2& v : c) {
            const Pixel64 p = vertex_pixel(v);
            v = glm::dvec2{static_cast<double>(p.x) + 0.5, static_cast<double>(p.y) + 0.5};
        }
    LongestRunSink sink(mask, given.spans);
    parity_fill(traced, mask.width, mask.height, sink);
    return sink.seed();
}

}  // namespace shadelab::core
