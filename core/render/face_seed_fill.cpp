#include "core/render/face_seed_fill.h"

#include <algorithm>
#include <cstdint>

#include <glm/vec2.hpp>

#include "core/raster/outline.h"
#include "core/raster/region_mask.h"
#include "core/raster/seed_fill.h"
#include "core/raster/span_sink.h"

namespace shadelab::core {

namespace {

/// A cell reached by a fill that leaked out of the outline: neither open nor filled.
constexpr std::uint8_t kDropped = 3;

class SpanRecorder final : public SpanSink {
public:
    explicit SpanRecorder(std::vector<RowSpan>& spans) : spans_(spans) {}
    void span(int y, int x0, int x1) override { spans_.push_back({y, x0, x1}); }

private:
    std::vector<RowSpan>& spans_;
};

}  // namespace

void seed_fill_face(const Contour& outline, int width, int height, int connectivity,
                    std::vector<RowSpan>& out) {
    const std::span<const Contour> contours(&outline, 1);
    const Connectivity fill_conn = connectivity == 8 ? Connectivity::k8 : Connectivity::k4;

    // ---- Parity pixels (the seeds) and outline pixels, on the canvas ----------------------
    std::vector<RowSpan> parity;
    SpanRecorder recorder(parity);
    parity_fill(contours, width, height, recorder);
    std::vector<glm::ivec2> edge_pixels;
    for_each_outline_pixel(contours, sealing_outline(fill_conn), width, height,
                           [&](int x, int y) { edge_pixels.push_back({x, y}); });
    if (parity.empty() && edge_pixels.empty()) return;

    // ---- The mask: bounding box plus a one-pixel ring, clipped to the canvas ---------------
    int min_x = width, min_y = height, max_x = -1, max_y = -1;
    for (const RowSpan& s : parity) {
        min_x = std::min(min_x, s.x0);
        max_x = std::max(max_x, s.x1 - 1);
        min_y = std::min(min_y, s.y);
        max_y = std::max(max_y, s.y);
    }
    for (const glm::ivec2& p : edge_pixels) {
        min_x = std::min(min_x, p.x);
        max_x = std::max(max_x, p.x);
        min_y = std::min(min_y, p.y);
        max_y = std::max(max_y, p.y);
    }
    const int x0 = std::max(0, min_x - 1), y0 = std::max(0, min_y - 1);
    const int x1 = std::min(width, max_x + 2), y1 = std::min(height, max_y + 2);
    RegionMask mask(x1 - x0, y1 - y0, RegionMask::kOpen);
    for (const glm::ivec2& p : edge_pixels) mask.set(p.x - x0, p.y - y0, RegionMask::kBlocked);
    // The ring cells inside the canvas: outside the outline by construction.
    auto on_ring = [&](int lx, int ly) {
        return (lx == 0 && x0 == min_x - 1) || (ly == 0 && y0 == min_y - 1) ||
               (lx == mask.width - 1 && x1 == max_x + 2) ||
               (ly == mask.height - 1 && y1 == max_y + 2);
    };

    // ---- Seed fill from every parity pixel not reached yet --------------------------------
    SeedFillOptions options;
    options.connectivity = fill_conn;
    options.method = SeedFillMethod::kSpan;
    std::vector<std::uint32_t> component;
    for (const RowSpan& s : parity) {
        for (int x = s.x0; x < s.x1; ++x) {
            const int lx = x - x0, ly = s.y - y0;
            if (mask.at(lx, ly) != RegionMask::kOpen) continue;
            component.clear();
            if (!seed_fill(mask, {lx, ly}, options, nullptr, &component)) continue;
            bool leaked = false;
            for (std::uint32_t idx : component) {
                const int cx = static_cast<int>(idx % static_cast<std::uint32_t>(mask.width));
                const int cy = static_cast<int>(idx / static_cast<std::uint32_t>(mask.width));
                if (on_ring(cx, cy)) {
                    leaked = true;
                    break;
                }
            }
            if (leaked)
                for (std::uint32_t idx : component) mask.cells[idx] = kDropped;
        }
    }

    // ---- Coverage: filled, outline and parity pixels, as spans ----------------------------
    std::vector<std::uint8_t> parity_row(static_cast<std::size_t>(mask.width));
    std::size_t next = 0;
    for (int y = y0; y < y1; ++y) {
        std::fill(parity_row.begin(), parity_row.end(), 0);
        for (; next < parity.size() && parity[next].y == y; ++next)
            for (int x = parity[next].x0; x < parity[next].x1; ++x)
                parity_row[static_cast<std::size_t>(x - x0)] = 1;
        auto covered = [&](int x) {
            const std::uint8_t c = mask.at(x - x0, y - y0);
            return c == RegionMask::kFilled || c == RegionMask::kBlocked ||
                   parity_row[static_cast<std::size_t>(x - x0)] != 0;
        };
        int x = x0;
        while (x < x1) {
            while (x < x1 && !covered(x)) ++x;
            const int start = x;
            while (x < x1 && covered(x)) ++x;
            if (x > start) out.push_back({y, start, x});
        }
    }
}

}  // namespace shadelab::core
