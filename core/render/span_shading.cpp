#include "core/render/span_shading.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/render/avx2_paths.h"
#include "core/shading/illumination.h"

namespace shadelab::core::pipeline {

namespace {

/// q(v, 1.0) on both lanes: 0 where !(v > 0), 255 where v >= 1, else the truncation of
/// 255·v + 0.5 (the same product and sum per lane).
inline std::array<int, 2> quantize_unit2(Double2 v) {
    const Double2 scaled = 255.0 * v + 0.5;
#if defined(__SSE2__)
    const Double2 top = select2(_mm_cmpge_pd(v, splat2(1.0)), splat2(255.0), scaled);
    const __m128i t = _mm_cvttpd_epi32(select2(less2(splat2(0.0), v), top, splat2(0.0)));
    return {_mm_cvtsi128_si32(t), _mm_cvtsi128_si32(_mm_srli_si128(t, 4))};
#else
    std::array<int, 2> out{};
    for (int k = 0; k < 2; ++k)
        out[k] = !(v[k] > 0.0) ? 0 : (v[k] >= 1.0 ? 255 : static_cast<int>(scaled[k]));
    return out;
#endif
}

}  // namespace

void FaceShader::begin_band(int y0, int y1) {
    y0_ = y0;
    y1_ = y1;
    depth_.assign(static_cast<std::size_t>(y1 - y0) * static_cast<std::size_t>(frame_.width),
                  std::numeric_limits<double>::infinity());
}

void FaceShader::begin_face(const ScreenFace& face, const glm::dvec3& face_normal) {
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
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(frame_.width);
    const double gamma = frame_.options->gamma;
    // The depth buffer holds the band's rows only (it stays in cache).
    double* depth = depth_.data() + static_cast<std::size_t>(y - y0_) *
                                        static_cast<std::size_t>(frame_.width);
    std::uint8_t* rgb = image_.rgb.data() + row * 3;
    const double dz = zr - zl;
    const Shading shading = frame_.options->shading;
    if (shading == Shading::kFlat) {
        // One colour: only the depth is interpolated.
        const Rgb8 c = face_->flat;
        for (int i = x0; i < x1; ++i) {
            const double s = std::clamp((i + 0.5 - xl) * inv_width, 0.0, 1.0);
            const double z = zl + s * dz;
            double& d = depth[i];
            if (!(z < d)) continue;
            d = z;
            ++shaded_;
            std::uint8_t* px = rgb + static_cast<std::size_t>(i) * 3;
            px[0] = c[0];
            px[1] = c[1];
            px[2] = c[2];
        }
        return;
    }
    int i = x0;
    // Quads for Gouraud only where a span fills one: on shorter spans (tiny faces) the
    // masked lanes cost more than the scalar loop.
    if (avx2::kBuilt && frame_.avx2 && shading == Shading::kGouraud && x1 - x0 >= 4) {
        const std::array<double, 3> da{ar[0] - al[0], ar[1] - al[1], ar[2] - al[2]};
        gouraud_quads_avx2(x0, x1, xl, inv_width, zl, dz, al, da, depth, rgb, gamma);
        return;
    }
    if (avx2::kBuilt && frame_.avx2 && shading == Shading::kPhong) {
        std::array<double, 6> da{};
        for (std::size_t j = 0; j < 6; ++j) da[j] = ar[j] - al[j];
        phong_quads_avx2(x0, x1, xl, inv_width, zl, dz, al, da, depth, rgb, gamma);
        return;
    }
    if (shading == Shading::kPhong) {
        // Pixel pairs, one per lane: the scalar loop's operations in its order on each lane
        // (see Double2), so the bytes are the scalar loop's. The scalar loop below then has
        // nothing left to do.
        const Double2 zero = splat2(0.0), one = splat2(1.0);
        const Double2 infinity = splat2(std::numeric_limits<double>::infinity());
        std::array<double, 6> da{};
        for (std::size_t j = 0; j < 6; ++j) da[j] = ar[j] - al[j];
        // An odd last pixel runs as a pair too, its second lane masked off (a lane costs
        // as much as a pair).
        for (; i < x1; i += 2) {
            const Double2 centre = Double2{static_cast<double>(i), static_cast<double>(i + 1)} + 0.5;
            const Double2 t = (centre - xl) * inv_width;
            // std::clamp(t, 0.0, 1.0)
            const Double2 s = select2(less2(t, zero), zero, select2(less2(one, t), one, t));
            const Double2 z = zl + s * dz;
            const double next_depth =
                i + 1 < x1 ? depth[i + 1] : -std::numeric_limits<double>::infinity();
            const int nearer = bits2(less2(z, Double2{depth[i], next_depth}));
            if (nearer == 0) continue;
            const Vec3x2 p{al[0] + s * da[0], al[1] + s * da[1], al[2] + s * da[2]};
            Vec3x2 n{al[3] + s * da[3], al[4] + s * da[4], al[5] + s * da[5]};
            // normalized_or_zero(n), then the face normal where that is zero.
            const Double2 len2 = dot2(n, n);
            const Mask2 usable = and2(less2(zero, len2), less2(len2, infinity));
            const Double2 inv = 1.0 / sqrt2(len2);
            for (int j = 0; j < 3; ++j) n[j] = n[j] * inv;
            // The selects only where a lane is not a plain unit normal (rare).
            if (bits2(usable) != 3)
                for (int j = 0; j < 3; ++j) n[j] = select2(usable, n[j], zero);
            const Mask2 null =
                and2(and2(equal2(n[0], zero), equal2(n[1], zero)), equal2(n[2], zero));
            if (bits2(null) != 0)
                for (int j = 0; j < 3; ++j) n[j] = select2(null, splat2(face_normal_[j]), n[j]);
            const Vec3x2 c = (*kernel_)(p, n);
            std::array<std::array<std::uint8_t, 3>, 2> out;
            if (gamma == 1.0) {
                for (int j = 0; j < 3; ++j) {
                    const std::array<int, 2> v = quantize_unit2(c[j]);
                    out[0][static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(v[0]);
                    out[1][static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(v[1]);
                }
            } else {
                for (int k = 0; k < 2; ++k)
                    for (int j = 0; j < 3; ++j)
                        out[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)] =
                            quantize(c[j][k], gamma);
            }
            for (int k = 0; k < 2; ++k) {
                if ((nearer & (1 << k)) == 0) continue;
                depth[i + k] = z[k];
                ++shaded_;
                std::uint8_t* px = rgb + static_cast<std::size_t>(i + k) * 3;
                const auto& o = out[static_cast<std::size_t>(k)];
                px[0] = o[0];
                px[1] = o[1];
                px[2] = o[2];
            }
        }
    }
    for (; i < x1; ++i) {
        const double s = std::clamp((i + 0.5 - xl) * inv_width, 0.0, 1.0);
        const double z = zl + s * dz;
        double& d = depth[i];
        if (!(z < d)) continue;
        d = z;
        ++shaded_;
        Rgb8 c{};
        if (shading == Shading::kGouraud) {
            c = {q(al[0] + s * (ar[0] - al[0]), gamma), q(al[1] + s * (ar[1] - al[1]), gamma),
                 q(al[2] + s * (ar[2] - al[2]), gamma)};
        } else {
            const glm::dvec3 p(al[0] + s * (ar[0] - al[0]), al[1] + s * (ar[1] - al[1]),
                               al[2] + s * (ar[2] - al[2]));
            glm::dvec3 n = normalized_or_zero(glm::dvec3(al[3] + s * (ar[3] - al[3]),
                                                         al[4] + s * (ar[4] - al[4]),
                                                         al[5] + s * (ar[5] - al[5])));
            if (n == glm::dvec3(0.0)) n = face_normal_;
            c = to_rgb8((*kernel_)(p, n), gamma);
        }
        std::uint8_t* px = rgb + static_cast<std::size_t>(i) * 3;
        px[0] = c[0];
        px[1] = c[1];
        px[2] = c[2];
    }
}

void shade_seed_row(FaceShader& shader, const RowSpan* spans, std::size_t count, int y,
                    std::vector<EdgeCrossing>& crossings) {
    const glm::dvec3* s = shader.screen_data();
    const std::uint32_t n = shader.vertex_count();
    // The row's crossings, computed as the parity fill computes them.
    crossings.clear();
    const double yc = y + 0.5;
    for (std::uint32_t k = 0; k < n; ++k) {
        const glm::dvec3& a = s[k];
        const glm::dvec3& b = s[k + 1 == n ? 0 : k + 1];
        if (a.y == b.y) continue;
        const bool a_low = a.y < b.y;
        const glm::dvec3& lo = a_low ? a : b;
        const glm::dvec3& hi = a_low ? b : a;
        if (!(lo.y <= yc && yc < hi.y)) continue;
        const double x = lo.x + (yc - lo.y) * (hi.x - lo.x) / (hi.y - lo.y);
        const double t = (yc - a.y) / (b.y - a.y);
        crossings.push_back({x, k, t});
    }
    std::sort(crossings.begin(), crossings.end(),
              [](const EdgeCrossing& p, const EdgeCrossing& r) { return p.x < r.x; });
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
