/// \file
/// The renderer's four-lane loops (AVX2), the one source file of core compiled with -mavx2
/// (core/render/CMakeLists.txt). Each loop is, lane by lane, the portable loop it replaces: the
/// same operations in the same order (no FMA: -mfma is not given, and core is compiled with
/// -ffp-contract=off), so the bytes of a render do not depend on which path ran; the tests hold
/// the paths to the same bytes. Nothing here runs unless Frame::avx2 (the render's SIMD choice)
/// is set.

#include "core/render/avx2_paths.h"

#if defined(__x86_64__) && defined(__GNUC__)

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/raster/edge_walker.h"
#include "core/render/span_loops.h"
#include "core/render/span_shading.h"
#include "core/shading/lanes.h"

namespace shadelab::core::pipeline {

namespace avx2 {

void light_four(const IlluminationKernel& kernel, const glm::dvec3* position,
                const glm::dvec3* normal, glm::dvec3* color) {
    LaneVec3<Lane4> p, n;
    for (int j = 0; j < 3; ++j) {
        p[j] = Lane4(_mm256_set_pd(position[3][j], position[2][j], position[1][j], position[0][j]));
        n[j] = Lane4(_mm256_set_pd(normal[3][j], normal[2][j], normal[1][j], normal[0][j]));
    }
    const LaneVec3<Lane4> c = kernel.shade(p, n);
    for (int j = 0; j < 3; ++j) {
        alignas(32) double lanes[4];
        _mm256_store_pd(lanes, c[j].v);
        for (int k = 0; k < 4; ++k) color[k][j] = lanes[k];
    }
}

void light_eight(const IlluminationKernel& kernel, const glm::dvec3* position,
                 const glm::dvec3* normal, glm::dvec3* color) {
    LaneVec3<Lane8> p, n;
    for (int j = 0; j < 3; ++j) {
        p[j] = Lane8(_mm256_set_pd(position[3][j], position[2][j], position[1][j], position[0][j]),
                     _mm256_set_pd(position[7][j], position[6][j], position[5][j], position[4][j]));
        n[j] = Lane8(_mm256_set_pd(normal[3][j], normal[2][j], normal[1][j], normal[0][j]),
                     _mm256_set_pd(normal[7][j], normal[6][j], normal[5][j], normal[4][j]));
    }
    const LaneVec3<Lane8> c = kernel.shade(p, n);
    for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 8; ++k) color[k][j] = get(c[j], k);
}

std::int64_t gouraud_span4(const SpanRow& row, const std::array<double, kMaxAttributes>& al,
                           const std::array<double, kMaxAttributes>& da) {
    return gouraud_span<Lane4>(row, al, da);
}

std::int64_t phong_span4(const SpanRow& row, const std::array<double, kMaxAttributes>& al,
                         const std::array<double, kMaxAttributes>& da,
                         const IlluminationKernel& kernel, const glm::dvec3& face_normal,
                         PhongQueue& queue) {
    return phong_span_queued<Lane4, Lane8>(row, al, da, kernel, face_normal, queue);
}

void phong_flush4(PhongQueue& queue) { phong_flush<Lane8>(queue); }

/// first_centre_at_or_after(x, 0, hi) (edge_walker.h) on four lanes: ceil(x − 0.5) clamped to
/// [0, hi]. Exactly the smallest n with n + 0.5 >= x: for x >= 0.25, x − 0.5 is exact (for
/// x < 2^52; beyond, both clamp to hi), and for x in (−0.5, 0.25) both give 0; NaN gives 0 as
/// there (max returns its second operand).
[[gnu::always_inline]] inline std::array<int, 4> first_centres4(__m256d x, int hi) {
    const __m256d n =
        _mm256_round_pd(x - _mm256_set1_pd(0.5), _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    const __m256d clamped = _mm256_min_pd(_mm256_max_pd(n, _mm256_setzero_pd()),
                                          _mm256_set1_pd(static_cast<double>(hi)));
    alignas(16) std::array<int, 4> out;
    _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), _mm256_cvttpd_epi32(clamped));
    return out;
}

/// The vertex stage's loop for vertices [begin, end) four at a time (AVX2), each lane the scalar
/// loop's operations: GLM's matrix product (m0·x + m1·y) + (m2·z + m3·1), the near/far test,
/// the divide by w, the viewport and vertex_first_row; screen and row are written for every
/// vertex (those outside near/far are never read). Returns the first vertex left to the
/// scalar loop.
std::size_t project_quads(
    const glm::dmat4& m, const glm::dvec3* position, const glm::dvec3* normal, std::size_t begin,
    std::size_t end, double width_d, double height_d, int height, glm::dvec3* screen,
    int* vertex_row, std::uint8_t* flags) {
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    std::size_t v = begin;
    for (; v + 4 <= end; v += 4) {
        const glm::dvec3* p = position + v;
        const __m256d x = _mm256_set_pd(p[3].x, p[2].x, p[1].x, p[0].x);
        const __m256d y = _mm256_set_pd(p[3].y, p[2].y, p[1].y, p[0].y);
        const __m256d z = _mm256_set_pd(p[3].z, p[2].z, p[1].z, p[0].z);
        __m256d clip[4];
        for (int i = 0; i < 4; ++i)
            clip[i] = (_mm256_set1_pd(m[0][i]) * x + _mm256_set1_pd(m[1][i]) * y) +
                      (_mm256_set1_pd(m[2][i]) * z + _mm256_set1_pd(m[3][i]) * one);
        const __m256d in = _mm256_and_pd(_mm256_cmp_pd(clip[2] + clip[3], zero, _CMP_GE_OQ),
                                         _mm256_cmp_pd(clip[3] - clip[2], zero, _CMP_GE_OQ));
        const int in_bits = _mm256_movemask_pd(in);
        const __m256d inv_w = one / clip[3];
        alignas(32) double sx[4], sy[4], sz[4];
        _mm256_store_pd(sx, (clip[0] * inv_w + 1.0) * 0.5 * width_d);
        const __m256d screen_y = (1.0 - clip[1] * inv_w) * 0.5 * height_d;
        _mm256_store_pd(sy, screen_y);
        _mm256_store_pd(sz, clip[2] * inv_w);
        const std::array<int, 4> rows = first_centres4(screen_y, height);
        for (int k = 0; k < 4; ++k) {
            screen[v + k] = {sx[k], sy[k], sz[k]};
            vertex_row[v + k] = rows[static_cast<std::size_t>(k)];
            flags[v + k] = static_cast<std::uint8_t>(((in_bits >> k) & 1) != 0 ? kInside : 0) |
                           static_cast<std::uint8_t>(normal[v + k] != glm::dvec3(0.0) ? kOwnNormal : 0);
        }
    }
    return v;
}

}  // namespace avx2

using avx2::first_centres4;

namespace {

/// Lane k of a where m is set, else lane k of b.
[[gnu::always_inline]] inline __m256d select4(__m256d m, __m256d a, __m256d b) {
    return _mm256_blendv_pd(b, a, m);
}

/// q(v, 1.0) on four lanes: 0 where !(v > 0), 255 where v >= 1, else trunc(255·v + 0.5).
[[gnu::always_inline]] inline __m128i quantize4(__m256d v) {
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    const __m256d top = select4(_mm256_cmp_pd(v, one, _CMP_GE_OQ),
                                                    _mm256_set1_pd(255.0), 255.0 * v + 0.5);
    return _mm256_cvttpd_epi32(
        select4(_mm256_cmp_pd(zero, v, _CMP_LT_OQ), top, zero));
}

/// The byte mask of the pixels of a quad set in a four-bit lane mask (RGB, 3 bytes each).
constexpr std::array<std::array<std::uint8_t, 16>, 16> kPixelBytes = [] {
    std::array<std::array<std::uint8_t, 16>, 16> m{};
    for (int bits = 0; bits < 16; ++bits)
        for (int k = 0; k < 4; ++k)
            if ((bits & (1 << k)) != 0)
                for (int c = 0; c < 3; ++c)
                    m[static_cast<std::size_t>(bits)][static_cast<std::size_t>(3 * k + c)] = 0xff;
    return m;
}();

}  // namespace

/// The helpers of FaceShader's four-lane loops that read its state.
struct FaceShaderAvx2 {
    /// Gouraud (gamma 1) or flat pixels [x0, x1) of a row, four at a time without a branch per
    /// pixel: per lane the scalar loop's s, z, depth test, colour a + s·da (Gouraud; lanes 1-3
    /// of `a` / `da`, lane 0 being z) and q(v, 1.0) (quantize4), written through masks: the
    /// quad's four depths and its 12 bytes read, the nearer lanes blended in, all written back.
    /// Precondition: x1 + 3 <= width, so the four depths and 12 bytes of every quad lie in the
    /// row (a row belongs to one band, so no other thread writes them).
    static void masked_quads(FaceShader& sh, int x0, int x1, double xl, double inv_width,
                                                      double zl, double dz, __m256d a, __m256d da,
                                                      double* depth, std::uint8_t* rgb) {
        const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
        const bool flat = sh.frame_.options->shading == Shading::kFlat;
        __m128i bytes = _mm_setzero_si128();  // flat: the face's colour in all four pixels
        if (flat) {
            const Rgb8 c = sh.face_->flat;
            bytes = _mm_setr_epi8(static_cast<char>(c[0]), static_cast<char>(c[1]),
                                  static_cast<char>(c[2]), static_cast<char>(c[0]),
                                  static_cast<char>(c[1]), static_cast<char>(c[2]),
                                  static_cast<char>(c[0]), static_cast<char>(c[1]),
                                  static_cast<char>(c[2]), static_cast<char>(c[0]),
                                  static_cast<char>(c[1]), static_cast<char>(c[2]), 0, 0, 0, 0);
        }
        alignas(32) double av[4], dv[4];
        _mm256_store_pd(av, a);
        _mm256_store_pd(dv, da);
        // The pixel centres i + k + 0.5, stepped by 4 (exact values); lane k of the quad at i
        // is inside the span when its centre is below x1 + 0.5 (i + k < x1).
        __m256d centre = _mm256_set_pd(3.0, 2.0, 1.0, 0.0) + (static_cast<double>(x0) + 0.5);
        const __m256d end = _mm256_set1_pd(static_cast<double>(x1) + 0.5);
        std::int64_t shaded = 0;
        for (int i = x0; i < x1; i += 4, centre = centre + 4.0) {
            const __m256d t = (centre - xl) * inv_width;
            // std::clamp(t, 0.0, 1.0)
            const __m256d s = select4(
                _mm256_cmp_pd(t, zero, _CMP_LT_OQ), zero,
                select4(_mm256_cmp_pd(one, t, _CMP_LT_OQ), one, t));
            const __m256d z = zl + s * dz;
            // Lanes at or past x1 are never nearer.
            const __m256d inside = _mm256_cmp_pd(centre, end, _CMP_LT_OQ);
            const __m256d old_z = _mm256_loadu_pd(depth + i);
            const __m256d nearer = _mm256_and_pd(inside, _mm256_cmp_pd(z, old_z, _CMP_LT_OQ));
            const int bits = _mm256_movemask_pd(nearer);
            if (bits == 0) continue;
            shaded += __builtin_popcount(static_cast<unsigned>(bits));
            // The nearer lanes' depths blended into the four read (a masked store is slow on
            // some CPUs, e.g. AMD's); the others are written back unchanged.
            _mm256_storeu_pd(depth + i, _mm256_blendv_pd(old_z, z, nearer));
            if (!flat) {
                __m128i q[3];
                for (int j = 0; j < 3; ++j) q[j] = quantize4(av[j + 1] + s * dv[j + 1]);
                // r0..r3 g0..g3 b0..b3 as bytes, then interleaved to r0 g0 b0 r1 g1 b1 ...
                const __m128i packed = _mm_packus_epi16(_mm_packus_epi32(q[0], q[1]),
                                                        _mm_packus_epi32(q[2], q[2]));
                bytes = _mm_shuffle_epi8(packed, _mm_setr_epi8(0, 4, 8, 1, 5, 9, 2, 6, 10, 3, 7,
                                                               11, -1, -1, -1, -1));
            }
            std::uint8_t* px = rgb + static_cast<std::size_t>(i) * 3;
            std::int32_t tail;
            std::memcpy(&tail, px + 8, 4);
            const __m128i old = _mm_insert_epi32(
                _mm_loadl_epi64(reinterpret_cast<const __m128i*>(px)), tail, 2);
            const __m128i mask = _mm_loadu_si128(
                reinterpret_cast<const __m128i*>(kPixelBytes[static_cast<std::size_t>(bits)].data()));
            const __m128i out = _mm_blendv_epi8(old, bytes, mask);
            _mm_storel_epi64(reinterpret_cast<__m128i*>(px), out);
            tail = _mm_extract_epi32(out, 2);
            std::memcpy(px + 8, &tail, 4);
        }
        sh.shaded_ += shaded;
    }

    /// shade_pixels for Gouraud and flat on row y, the crossings' depth and colour interpolated
    /// from the four-lane vertex values (z, r, g, b) at edge parameters tl and tr (at_crossing's
    /// operations on each lane), the pixels as shade_pixels shades them. gamma: the options'.
    [[gnu::always_inline]] static inline void gouraud_or_flat_row(
        FaceShader& sh, int y, int x0, int x1, double xl, double inv_width, __m256d l0, __m256d l1, double tl,
        __m256d r0, __m256d r1, double tr, double gamma) {
        const __m256d left = l0 + _mm256_set1_pd(tl) * (l1 - l0);
        const __m256d right = r0 + _mm256_set1_pd(tr) * (r1 - r0);
        alignas(32) double lv[4], dv[4];
        _mm256_store_pd(lv, left);
        _mm256_store_pd(dv, right - left);  // dz = zr − zl, da[j] = ar[j] − al[j]
        const double zl = lv[0], dz = dv[0];
        sh.filled_ += x1 - x0;
        double* depth = sh.depth_.data() + static_cast<std::size_t>(y - sh.y0_) *
                                            static_cast<std::size_t>(sh.frame_.width);
        std::uint8_t* rgb = sh.image_.rgb.data() +
                            static_cast<std::size_t>(y) * static_cast<std::size_t>(sh.frame_.width) * 3;
        const SpanRow row{x0, x1, xl, inv_width, zl, dz, depth, rgb, gamma};
        if (sh.frame_.options->shading == Shading::kFlat) {
            if (x1 <= sh.frame_.width - 3)
                masked_quads(sh, x0, x1, xl, inv_width, zl, dz, left, right - left, depth, rgb);
            else
                sh.shaded_ += flat_span<Lane1>(row, sh.face_->flat);
            return;
        }
        if (gamma == 1.0 && x1 <= sh.frame_.width - 3) {
            masked_quads(sh, x0, x1, xl, inv_width, zl, dz, left, right - left, depth, rgb);
            return;
        }
        const std::array<double, kMaxAttributes> al{lv[1], lv[2], lv[3]};
        const std::array<double, kMaxAttributes> da{dv[1], dv[2], dv[3]};
        if (x1 - x0 >= 4)
            sh.shaded_ += gouraud_span<Lane4>(row, al, da);
        else
            sh.shaded_ += gouraud_span<Lane1>(row, al, da);
    }
};

namespace {

/// Four rows of a triangle's walk, left crossing first: for row r0 + j, the crossings xl[j],
/// xr[j] of edges kl[j], kr[j] at edge parameters tl[j], tr[j], the span [x0[j], x1[j]) and
/// inv[j] = (xr − xl > 0 ? 1 / (xr − xl) : 0).
struct RowQuad {
    alignas(32) double c[4][4];  // row j: (xl, xr, tl, tr)
    int kl[4], kr[4];
    std::array<int, 4> x0, x1;
    alignas(32) double inv[4];
};

/// walk_face_rows of a triangle in rows [y0, y1), four rows at a time: the edges set up by the
/// walker's scan_edge (edge_walker.h) from the vertices s (x, y px) and their vertex_first_row
/// vrow, a row's four quotients (y − y0)·dx / dy of both crossings and (y − yk)·1 / dyk of both
/// edge parameters (the product by 1 is exact) in one four-lane division, ordered by (x, edge)
/// as the walker orders them, and the 1 / (xr − xl) of four rows in another. visit(r0, rows,
/// quad) for each group of `rows` <= 4 rows from r0. False, with nothing visited, when a
/// vertex's x or y is not finite (the walker drops such edges).
template <class Visit>
[[gnu::always_inline]] inline bool walk_triangle4(const glm::dvec3* s, const int* vrow, int y0,
                                                  int y1, int width, Visit&& visit) {
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(s[k].x) || !std::isfinite(s[k].y)) return false;
    ScanEdge e[3];
    int lo = y1, hi = y0;
    for (int k = 0; k < 3; ++k) {
        const int k1 = k == 2 ? 0 : k + 1;
        // A horizontal edge has first == end (one y, one row): never active.
        e[k] = scan_edge(s[k].x, s[k].y, s[k1].x, s[k1].y, vrow[k], vrow[k1],
                         static_cast<std::uint32_t>(k));
        if (e[k].first < e[k].end) {
            lo = std::min(lo, e[k].first);
            hi = std::max(hi, e[k].end);
        }
    }
    lo = std::max(lo, y0);
    hi = std::min(hi, y1);
    RowQuad quad;
    for (int r0 = lo; r0 < hi; r0 += 4) {
        const int rows = std::min(4, hi - r0);
        for (int j = rows; j < 4; ++j)
            for (int i = 0; i < 4; ++i) quad.c[j][i] = 0.0;
        for (int j = 0; j < rows; ++j) {
            const int row = r0 + j;
            // Edge k is active on rows [first, end). On a row of [lo, hi) exactly two are
            // (edge k's rows are those between its end rows, and around a triangle every
            // row lies between the rows of 0 or 2 of its edges): a < b, the first and second.
            const int mask = static_cast<int>(e[0].first <= row && row < e[0].end) |
                             (static_cast<int>(e[1].first <= row && row < e[1].end) << 1) |
                             (static_cast<int>(e[2].first <= row && row < e[2].end) << 2);
            const int a = (mask & 1) != 0 ? 0 : 1;
            const int b = (mask & 4) != 0 ? 2 : 1;
            const double y = static_cast<double>(row) + 0.5;
            // crossing_x and crossing_t of both edges, one lane each.
            const __m256d num =
                (_mm256_set1_pd(y) - _mm256_set_pd(e[b].yk, e[a].yk, e[b].y0, e[a].y0)) *
                _mm256_set_pd(1.0, 1.0, e[b].dx, e[a].dx);
            const __m256d quotient = num / _mm256_set_pd(e[b].dyk, e[a].dyk, e[b].dy, e[a].dy);
            // (xa, xb, ta, tb): x0 added on the crossing lanes only (t + 0 could turn −0
            // into +0).
            const __m256d v = _mm256_blend_pd(
                quotient, quotient + _mm256_set_pd(e[b].x0, e[a].x0, e[b].x0, e[a].x0), 0b0011);
            // crosses_after(xa, a, xb, b) with a < b: xa > xb; swapped without a branch.
            const __m256d swapped = _mm256_permute_pd(v, 0b0101);
            const __m256d greater = _mm256_cmp_pd(v, swapped, _CMP_GT_OQ);
            _mm256_store_pd(quad.c[j], _mm256_blendv_pd(v, swapped,
                                                        _mm256_permute4x64_pd(greater, 0)));
            const bool swap = (_mm256_movemask_pd(greater) & 1) != 0;
            quad.kl[j] = swap ? b : a;
            quad.kr[j] = a + b - quad.kl[j];
        }
        const __m256d xl = _mm256_set_pd(quad.c[3][0], quad.c[2][0], quad.c[1][0], quad.c[0][0]);
        const __m256d xr = _mm256_set_pd(quad.c[3][1], quad.c[2][1], quad.c[1][1], quad.c[0][1]);
        quad.x0 = first_centres4(xl, width);
        quad.x1 = first_centres4(xr, width);
        // shade_run's 1 / (xr − xl), four rows at once.
        const __m256d w = xr - xl;
        _mm256_store_pd(quad.inv, _mm256_and_pd(_mm256_cmp_pd(w, _mm256_setzero_pd(), _CMP_GT_OQ),
                                                _mm256_set1_pd(1.0) / w));
        visit(r0, rows, quad);
    }
    return true;
}

}  // namespace

namespace avx2 {

bool triangle_rows(const glm::dvec3* s, const int* vrow, int y0, int y1, int width,
                   std::vector<TriangleRow>& out) {
    out.clear();
    return walk_triangle4(s, vrow, y0, y1, width, [&](int r0, int rows, const RowQuad& q) {
        for (int j = 0; j < rows; ++j)
            if (q.x0[static_cast<std::size_t>(j)] < q.x1[static_cast<std::size_t>(j)])
                out.push_back(TriangleRow{r0 + j, q.x0[static_cast<std::size_t>(j)],
                                          q.x1[static_cast<std::size_t>(j)], q.c[j][0], q.c[j][1],
                                          q.c[j][2], q.c[j][3],
                                          static_cast<std::uint32_t>(q.kl[j]),
                                          static_cast<std::uint32_t>(q.kr[j]), q.inv[j]});
    });
}

}  // namespace avx2

/// walk_face_rows + span() of a triangle (the band's usual face) in this band: walk_triangle4's
/// rows, shaded as span() shades them. s: the vertices (x, y px, z ndc), vrow their
/// vertex_first_row, attr their attributes (stride each). False, with nothing drawn, when a
/// vertex's x or y is not finite (walk_face_rows skips such edges).
bool FaceShader::triangle_avx2(const glm::dvec3* s, const int* vrow,
                                              const double* attr, int width) {
    const std::size_t stride = frame_.stride;
    const double gamma = frame_.options->gamma;
    // Gouraud and flat: depth and colour of vertex k as one four-lane value (z, r, g, b;
    // flat: z, 0, 0, 0), so a crossing's four interpolations are one.
    const Shading shading = frame_.options->shading;
    const bool gouraud_or_flat = shading != Shading::kPhong;
    __m256d zc[3];
    for (int k = 0; k < 3; ++k) {
        const double* a = attr + static_cast<std::size_t>(k) * stride;
        zc[k] = shading == Shading::kGouraud ? _mm256_set_pd(a[2], a[1], a[0], s[k].z)
                                             : _mm256_set_pd(0.0, 0.0, 0.0, s[k].z);
    }
    // Phong: vertex k's attributes and depth as (x, y, z, nx), (ny, nz, depth, 0), and edge k's
    // differences to vertex k + 1 (at_crossing's a1 − a0).
    __m256d pa[3], pb[3], ea[3], eb[3];
    if (!gouraud_or_flat) {
        for (int k = 0; k < 3; ++k) {
            const double* a = attr + static_cast<std::size_t>(k) * stride;
            pa[k] = _mm256_loadu_pd(a);
            pb[k] = _mm256_set_pd(0.0, s[k].z, a[5], a[4]);
        }
        for (int k = 0; k < 3; ++k) {
            const int k1 = k == 2 ? 0 : k + 1;
            ea[k] = pa[k1] - pa[k];
            eb[k] = pb[k1] - pb[k];
        }
    }
    const std::size_t fw = static_cast<std::size_t>(frame_.width);
    return walk_triangle4(s, vrow, y0_, y1_, width, [&](int r0, int rows, const RowQuad& q)
                                                        __attribute__((always_inline)) {
        const std::array<int, 4>& ix0 = q.x0;
        const std::array<int, 4>& ix1 = q.x1;
        if (gouraud_or_flat) {
            for (int j = 0; j < rows; ++j)
                if (ix0[j] < ix1[j])
                    FaceShaderAvx2::gouraud_or_flat_row(
                        *this, r0 + j, ix0[j], ix1[j], q.c[j][0], q.inv[j], zc[q.kl[j]],
                        zc[q.kl[j] == 2 ? 0 : q.kl[j] + 1], q.c[j][2], zc[q.kr[j]],
                        zc[q.kr[j] == 2 ? 0 : q.kr[j] + 1], q.c[j][3], gamma);
            return;
        }
        // Phong: a crossing's position, normal and depth as two four-lane values (x, y, z, nx)
        // and (ny, nz, depth, 0): at_crossing's a0 + t·(a1 − a0) on each lane.
        for (int j = 0; j < rows; ++j) {
            if (ix0[j] >= ix1[j]) continue;
            const int kl = q.kl[j], kr = q.kr[j];
            const __m256d tl = _mm256_set1_pd(q.c[j][2]), tr = _mm256_set1_pd(q.c[j][3]);
            const __m256d la = pa[kl] + tl * ea[kl], lb = pb[kl] + tl * eb[kl];
            const __m256d ra = pa[kr] + tr * ea[kr], rb = pb[kr] + tr * eb[kr];
            alignas(32) double lv[8], dv[8];
            _mm256_store_pd(lv, la);
            _mm256_store_pd(lv + 4, lb);
            _mm256_store_pd(dv, ra - la);  // da[j] = ar[j] − al[j], dz = zr − zl
            _mm256_store_pd(dv + 4, rb - lb);
            const std::array<double, kMaxAttributes> al{lv[0], lv[1], lv[2], lv[3], lv[4], lv[5]};
            const std::array<double, kMaxAttributes> da{dv[0], dv[1], dv[2], dv[3], dv[4], dv[5]};
            const int y = r0 + j;
            filled_ += ix1[j] - ix0[j];
            const SpanRow row{ix0[j], ix1[j], q.c[j][0], q.inv[j], lv[6], dv[6],
                              depth_.data() + static_cast<std::size_t>(y - y0_) * fw,
                              image_.rgb.data() + static_cast<std::size_t>(y) * fw * 3, gamma};
            shaded_ += phong_span_queued<Lane4, Lane8>(row, al, da, *kernel_, face_normal_, queue_);
        }
    });
}

}  // namespace shadelab::core::pipeline

#endif
