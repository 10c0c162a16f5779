#include "core/render/face_seed_fill.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include <glm/vec2.hpp>

#include "core/raster/span_sink.h"

namespace shadelab::core {

namespace {

constexpr std::uint8_t kOutline = 1;
constexpr std::uint8_t kFilled = 2;
constexpr std::uint8_t kParity = 4;
constexpr std::uint8_t kDropped = 8;  ///< reached by a seed fill that leaked out of the outline
constexpr std::uint8_t kStop = kOutline | kFilled | kDropped;

/// Sutherland–Hodgman against one axis-aligned half plane: keeps sign * (p[axis] - bound) <= 0.
void clip_axis(const Contour& in, Contour& out, int axis, double bound, double sign) {
    out.clear();
    const std::size_t n = in.size();
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec2& a = in[i];
        const glm::dvec2& b = in[(i + 1) % n];
        const double da = sign * (a[axis] - bound);
        const double db = sign * (b[axis] - bound);
        if (da <= 0.0) out.push_back(a);
        if ((da <= 0.0) != (db <= 0.0)) {
            const double t = da / (da - db);
            glm::dvec2 p = a + t * (b - a);
            p[axis] = bound;
            out.push_back(p);
        }
    }
}

/// A pixel mask over [x0, x0 + w) x [y0, y0 + h) of canvas coordinates.
struct Mask {
    int x0 = 0, y0 = 0, w = 0, h = 0;
    std::vector<std::uint8_t> bits;
    std::uint8_t& at(int x, int y) {
        return bits[static_cast<std::size_t>(y - y0) * static_cast<std::size_t>(w) +
                    static_cast<std::size_t>(x - x0)];
    }
    [[nodiscard]] bool border(int x, int y) const {
        return x == x0 || y == y0 || x == x0 + w - 1 || y == y0 + h - 1;
    }
};

/// Draws the segment between pixels a and b: 8-connected (Bresenham) or, when `four`,
/// 4-connected (a step in x or y, never both).
void draw_line(Mask& mask, int ax, int ay, int bx, int by, bool four) {
    const int sx = ax < bx ? 1 : -1, sy = ay < by ? 1 : -1;
    if (four) {
        // Walk the grid (one step in x or y at a time), taking the step whose pixel centre is
        // nearer the ideal line: compare (ix + 1/2) / dx with (iy + 1/2) / dy exactly.
        const std::int64_t dx = std::abs(static_cast<std::int64_t>(bx) - ax);
        const std::int64_t dy = std::abs(static_cast<std::int64_t>(by) - ay);
        int x = ax, y = ay;
        mask.at(x, y) |= kOutline;
        for (std::int64_t ix = 0, iy = 0; ix < dx || iy < dy;) {
            if ((1 + 2 * ix) * dy < (1 + 2 * iy) * dx) {
                x += sx;
                ++ix;
            } else {
                y += sy;
                ++iy;
            }
            mask.at(x, y) |= kOutline;
        }
        return;
    }
    // Bresenham: 8-connected.
    const int dx = std::abs(bx - ax), dy = -std::abs(by - ay);
    int err = dx + dy;
    int x = ax, y = ay;
    for (;;) {
        mask.at(x, y) |= kOutline;
        if (x == bx && y == by) return;
        const int e2 = 2 * err;
        if (e2 >= dy) {
            err += dy;
            x += sx;
        }
        if (e2 <= dx) {
            err += dx;
            y += sy;
        }
    }
}

class ParityMarker final : public SpanSink {
public:
    explicit ParityMarker(Mask& mask) : mask_(mask) {}
    void span(int y, int x0, int x1) override {
        for (int x = x0; x < x1; ++x) mask_.at(x, y) |= kParity;
    }

private:
    Mask& mask_;
};

}  // namespace

void seed_fill_face(const Contour& outline, int width, int height, int connectivity,
                    std::vector<RowSpan>& out) {
    // Clip to one pixel beyond the canvas: the outline stays closed and bounded.
    Contour a = outline, b;
    clip_axis(a, b, 0, -1.0, -1.0);
    clip_axis(b, a, 0, width + 1.0, 1.0);
    clip_axis(a, b, 1, -1.0, -1.0);
    clip_axis(b, a, 1, height + 1.0, 1.0);
    if (a.size() < 3) return;

    // Vertex (x, y) -> pixel (floor(x), floor(y)); the mask is their bounding box plus a ring.
    std::vector<glm::ivec2> pixel(a.size());
    int min_x = width + 1, min_y = height + 1, max_x = -1, max_y = -1;
    for (std::size_t i = 0; i < a.size(); ++i) {
        pixel[i] = {static_cast<int>(std::floor(a[i].x)), static_cast<int>(std::floor(a[i].y))};
        min_x = std::min(min_x, pixel[i].x);
        min_y = std::min(min_y, pixel[i].y);
        max_x = std::max(max_x, pixel[i].x);
        max_y = std::max(max_y, pixel[i].y);
    }
    Mask mask;
    mask.x0 = min_x - 1;
    mask.y0 = min_y - 1;
    mask.w = max_x - min_x + 3;
    mask.h = max_y - min_y + 3;
    mask.bits.assign(static_cast<std::size_t>(mask.w) * static_cast<std::size_t>(mask.h), 0);

    const bool four_connected_fill = connectivity != 8;
    for (std::size_t i = 0; i < pixel.size(); ++i) {
        const glm::ivec2 p = pixel[i], q = pixel[(i + 1) % pixel.size()];
        draw_line(mask, p.x, p.y, q.x, q.y, /*four=*/!four_connected_fill);
    }

    // Parity pixels inside the canvas: the seeds.
    const std::span<const Contour> contours(&a, 1);
    ParityMarker marker(mask);
    parity_fill(contours, width, height, marker);

    // Seed fill every parity pixel not reached yet.
    std::vector<glm::ivec2> stack, component;
    const int ys = std::max(mask.y0, 0), ye = std::min(mask.y0 + mask.h, height);
    const int xs = std::max(mask.x0, 0), xe = std::min(mask.x0 + mask.w, width);
    for (int y = ys; y < ye; ++y) {
        for (int x = xs; x < xe; ++x) {
            const std::uint8_t m = mask.at(x, y);
            if (!(m & kParity) || (m & kStop)) continue;
            bool leaked = false;
            component.clear();
            stack.assign(1, {x, y});
            mask.at(x, y) |= kFilled;
            while (!stack.empty()) {
                const glm::ivec2 p = stack.back();
                stack.pop_back();
                component.push_back(p);
                if (mask.border(p.x, p.y)) leaked = true;
                for (int dy = -1; dy <= 1; ++dy) {
                    for (int dx = -1; dx <= 1; ++dx) {
                        if (dx == 0 && dy == 0) continue;
                        if (four_connected_fill && dx != 0 && dy != 0) continue;
                        const int nx = p.x + dx, ny = p.y + dy;
                        if (nx < mask.x0 || ny < mask.y0 || nx >= mask.x0 + mask.w ||
                            ny >= mask.y0 + mask.h)
                            continue;
                        std::uint8_t& nm = mask.at(nx, ny);
                        if (nm & kStop) continue;
                        nm |= kFilled;
                        stack.push_back({nx, ny});
                    }
                }
            }
            // Outside the rasterized outline: keep only its parity pixels, and mark it dropped
            // so no later seed enters it again.
            if (leaked)
                for (const glm::ivec2& p : component) {
                    std::uint8_t& pm = mask.at(p.x, p.y);
                    pm = static_cast<std::uint8_t>((pm & ~kFilled) | kDropped);
                }
        }
    }

    // Coverage: outline, filled, parity; as spans inside the canvas.
    for (int y = ys; y < ye; ++y) {
        int x = xs;
        while (x < xe) {
            while (x < xe && !(mask.at(x, y) & (kOutline | kFilled | kParity))) ++x;
            const int start = x;
            while (x < xe && (mask.at(x, y) & (kOutline | kFilled | kParity))) ++x;
            if (x > start) out.push_back({y, start, x});
        }
    }
}

}  // namespace shadelab::core
