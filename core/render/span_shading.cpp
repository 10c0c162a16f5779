#include "core/render/span_shading.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/raster/edge_walker.h"
#include "core/shading/lanes.h"

#include "core/render/avx2_paths.h"
#include "core/render/span_loops.h"
#include "core/shading/illumination.h"

namespace shadelab::core::pipeline {

void FaceShader::begin_band(int y0, int y1) {
    y0_ = y0;
    y1_ = y1;
    queue_.clear();
    queue_.kernel = nullptr;
    batch_.slots = batch_.rows = 0;
    depth_.assign(static_cast<std::size_t>(y1 - y0) * static_cast<std::size_t>(frame_.width),
                  std::numeric_limits<double>::infinity());
}

void FaceShader::end_band() {
    if (avx2::kBuilt && batch_.slots != 0) flush_rows();
    if (queue_.count == 0) return;
    if (frame_.simd == Simd::kAvx2)
        avx2::phong_flush4(queue_);
    else
        phong_flush<Lane2>(queue_);
}

void FaceShader::begin_face(const ScreenFace& face, const glm::dvec3& face_normal) {
    if (avx2::kBuilt && batch_.slots != 0) flush_rows();
    face_ = &face;
    kernel_ = &frame_.kernels[face.material];
    face_normal_ = face_normal;
    n_ = face.count;
    screen_.resize(n_);
    rows_.resize(n_);
    attr_.resize(static_cast<std::size_t>(n_) * frame_.stride);
}

void FaceShader::begin_triangle(const ScreenFace& face, const glm::dvec3& face_normal) {
    face_ = &face;  // flat reads its colour; only Phong reads the kernel
    kernel_ = frame_.options->shading == Shading::kPhong ? &frame_.kernels[face.material]
                                                         : nullptr;
    face_normal_ = face_normal;
    n_ = 3;
}

void FaceShader::span(int y, int x0, int x1, const EdgeCrossing& left,
                      const EdgeCrossing& right) {
    if (y < y0_ || y >= y1_) return;
    double zl, zr;
    std::array<double, kMaxAttributes> al{}, ar{};
    at_crossing(left, zl, al);
    at_crossing(right, zr, ar);
    shade_run(y, x0, x1, left.x, right.x, zl, zr, al, ar);
}

void FaceShader::shade_pixels(int y, int x0, int x1, double xl, double inv_width, double zl,
                              double zr, const std::array<double, kMaxAttributes>& al,
                              const std::array<double, kMaxAttributes>& ar) {
    filled_ += x1 - x0;
    const auto width = static_cast<std::size_t>(frame_.width);
    // The depth buffer holds the band's rows only (it stays in cache).
    const SpanRow row{x0,
                      x1,
                      xl,
                      inv_width,
                      zl,
                      zr - zl,
                      depth_.data() + static_cast<std::size_t>(y - y0_) * width,
                      image_.rgb.data() + static_cast<std::size_t>(y) * width * 3,
                      frame_.options->gamma};
    std::array<double, kMaxAttributes> da{};
    for (std::size_t j = 0; j < frame_.stride; ++j) da[j] = ar[j] - al[j];
    switch (frame_.options->shading) {
        case Shading::kFlat:
            shaded_ += flat_span<Lane1>(row, face_->flat);
            return;
        case Shading::kGouraud:
            // Quads only where a span fills one: on shorter spans (tiny faces) the masked lanes
            // cost more than one lane.
            if (frame_.simd == Simd::kAvx2 && x1 - x0 >= 4)
                shaded_ += avx2::gouraud_span4(row, al, da);
            else
                shaded_ += gouraud_span<Lane1>(row, al, da);
            return;
        case Shading::kPhong:
            // Pairs and quads queue their pixels (the model runs on full groups of lanes); one
            // lane lights each pixel at once, the reference the others are held to.
            if (frame_.simd == Simd::kAvx2)
                shaded_ += avx2::phong_span4(row, al, da, *kernel_, face_normal_, queue_);
            else if (frame_.simd == Simd::kSse2)
                shaded_ += phong_span_queued<Lane2>(row, al, da, *kernel_, face_normal_, queue_);
            else
                shaded_ += phong_span<Lane1>(row, al, da, *kernel_, face_normal_);
            return;
    }
}

void shade_seed_row(FaceShader& shader, const RowSpan* spans, std::size_t count, int y,
                    BandScratch& scratch) {
    const glm::dvec3* s = shader.screen_data();
    const std::uint32_t n = shader.vertex_count();
    const double yc = y + 0.5;
    // The row's crossings, as the parity fill computes and orders them (edge_walker.h: the
    // face's edges walked over this one row), unclipped.
    std::vector<ScanEdge>& edges = scratch.edges;
    std::vector<ActiveEdge>& active = scratch.active;
    std::vector<EdgeCrossing>& crossings = scratch.crossings;
    edges.resize(n);
    active.resize(n);
    const int* rows = shader.rows().data();
    ScanEdge* end = polygon_edges(
        n, [s](std::size_t k) -> const glm::dvec3& { return s[k]; },
        [rows](std::size_t k) { return rows[k]; }, 0, edges.data());
    std::sort(edges.data(), end, [](const ScanEdge& l, const ScanEdge& r) {
        return l.first != r.first ? l.first < r.first : l.id < r.id;
    });
    crossings.clear();
    walk_edges<EdgeWalk{}>(
        std::span<const ScanEdge>(edges.data(), end), y, y + 1, shader.frame_width(),
        active.data(), [](int, int, int, const ActiveEdge&, const ActiveEdge&) {},
        [&](int, std::span<const ActiveEdge> row) {
            for (const ActiveEdge& a : row)
                crossings.push_back({a.x, a.edge->id, crossing_t(*a.edge, yc)});
        });
    std::array<double, kMaxAttributes> al{}, ar{};
    double zl = 0, zr = 0;
    for (std::size_t i = 0; i < count; ++i) {
        const RowSpan& span = spans[i];
        if (crossings.size() < 2) {
            // No crossing on this row: every pixel takes the nearest vertex.
            for (int x = span.x0; x < span.x1; ++x) {
                std::uint32_t best = 0;
                double best_d = std::numeric_limits<double>::infinity();
                for (std::uint32_t k = 0; k < n; ++k) {
                    const double dx = s[k].x - (x + 0.5), dy = s[k].y - yc;
                    const double d = dx * dx + dy * dy;
                    if (d < best_d) {
                        best_d = d;
                        best = k;
                    }
                }
                shader.at_vertex(best, zl, al);
                shader.shade_run(y, x, x + 1, 0.0, 0.0, zl, zl, al, al);
            }
            continue;
        }
        // Each pixel: the crossing pair (xl, xr) holding its centre, else the pair nearest it.
        for (int x = span.x0; x < span.x1; ++x) {
            const double c = x + 0.5;
            std::size_t best = 0;
            double best_d = std::numeric_limits<double>::infinity();
            for (std::size_t p = 0; p + 1 < crossings.size(); p += 2) {
                const double xl = crossings[p].x, xr = crossings[p + 1].x;
                const double d = c < xl ? xl - c : (c >= xr ? c - xr : 0.0);
                if (d < best_d) {
                    best_d = d;
                    best = p;
                }
            }
            shader.at_crossing(crossings[best], zl, al);
            shader.at_crossing(crossings[best + 1], zr, ar);
            shader.shade_run(y, x, x + 1, crossings[best].x, crossings[best + 1].x, zl, zr, al, ar);
        }
    }
}

}  // namespace shadelab::core::pipeline
