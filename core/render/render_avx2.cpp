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

void light_sixteen(const IlluminationKernel& kernel, const glm::dvec3* position,
                   const glm::dvec3* normal, glm::dvec3* color) {
    LaneVec3<Lane16> p, n;
    for (int j = 0; j < 3; ++j) {
        double pl[16], nl[16];
        for (int k = 0; k < 16; ++k) pl[k] = position[k][j], nl[k] = normal[k][j];
        p[j] = Lane16::load(pl);
        n[j] = Lane16::load(nl);
    }
    const LaneVec3<Lane16> c = kernel.shade(p, n);
    for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 16; ++k) color[k][j] = get(c[j], k);
}

std::int64_t gouraud_span4(const SpanRow& row, const std::array<double, kMaxAttributes>& al,
                           const std::array<double, kMaxAttributes>& da) {
    return gouraud_span<Lane4>(row, al, da);
}

std::int64_t phong_span4(const SpanRow& row, const std::array<double, kMaxAttributes>& al,
                         const std::array<double, kMaxAttributes>& da,
                         const IlluminationKernel& kernel, const glm::dvec3& face_normal,
                         PhongQueue& queue) {
    return phong_span_queued<Lane4, Lane16>(row, al, da, kernel, face_normal, queue);
}

void phong_flush4(PhongQueue& queue) { phong_flush<Lane16>(queue); }

/// first_centre_at_or_after(x, 0, hi) (edge_walker.h) on four lanes: ceil(x − 0.5) clamped to
/// [0, hi]. Exactly the smallest n with n + 0.5 >= x: for x >= 0.25, x − 0.5 is exact (for
/// x < 2^52; beyond, both clamp to hi), and for x in (−0.5, 0.25) both give 0; NaN gives 0 as
/// there (max returns its second operand).
/// The four ints as one vector (first_centres4i) or an array (first_centres4).
[[gnu::always_inline]] inline __m128i first_centres4i(__m256d x, int hi) {
    const __m256d n =
        _mm256_round_pd(x - _mm256_set1_pd(0.5), _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    const __m256d clamped = _mm256_min_pd(_mm256_max_pd(n, _mm256_setzero_pd()),
                                          _mm256_set1_pd(static_cast<double>(hi)));
    return _mm256_cvttpd_epi32(clamped);
}
[[gnu::always_inline]] inline std::array<int, 4> first_centres4(__m256d x, int hi) {
    alignas(16) std::array<int, 4> out;
    _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), first_centres4i(x, hi));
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
using avx2::first_centres4i;

namespace {

/// Lane k of a where m is set, else lane k of b.
[[gnu::always_inline]] inline __m256d select4(__m256d m, __m256d a, __m256d b) {
    return _mm256_blendv_pd(b, a, m);
}

/// q(v, 1.0) on four lanes as 32-bit ints, the bytes once saturated to [0, 255] (packus, as
/// masked_quads packs them): 0 where !(v > 0), 255 where v >= 1, else trunc(255·v + 0.5). That
/// is trunc(min(255, u)) for u = 255·v + 0.5: u >= 255.5 for v >= 1 and u in (255, 255.5) below
/// it both give 255; u in (0.5, 255.5) for v in (0, 1) gives trunc(u) itself; u <= 0.5 for
/// v <= 0 gives 0 or a negative int (INT_MIN beyond the range), and NaN (min returns its
/// second operand, u) INT_MIN, which saturate to 0.
[[gnu::always_inline]] inline __m128i quantize4_unsaturated(__m256d v) {
    return _mm256_cvttpd_epi32(_mm256_min_pd(_mm256_set1_pd(255.0), 255.0 * v + 0.5));
}

/// Edge k of a triangle as the walker sets it up (scan_edge), each figure in every lane; first
/// and end as doubles (exact), to compare with a row's number in a lane.
struct EdgeLanes {
    __m256d x0, y0, dx, dy, yk, dyk, first, end;
};

/// Four consecutive rows of a triangle's walk as the lanes of vectors, lane j row r0 + j (the
/// lanes of rows past the group's end hold values nobody reads). A row of the triangle has two
/// active edges a < b: a is edge 0 where m0 is set, else 1; b is edge 2 where m2 is set, else
/// 1. xa, xb: their crossings x0 + (y − y0)·dx / dy, ta, tb: their parameters (y − yk) / dyk
/// (crossing_x, crossing_t); swap: the lanes where the row's order is (b, a), crosses_after(xa,
/// a, xb, b) being xa > xb for a < b; xl, xr: the crossings in that order, [x0, x1) the span
/// (first_centre_at_or_after of each, clipped to the canvas) and inv = (xr − xl > 0 ?
/// 1 / (xr − xl) : 0), shade_run's.
struct RowLanes {
    __m256d m0, m2, swap;
    __m256d xa, xb, ta, tb;
    __m256d xl, xr, inv;
    __m128i x0, x1;
};

/// walk_face_rows of a triangle in rows [y0, y1), four rows at a time as the four lanes of
/// vectors: the edges set up by the walker's scan_edge (edge_walker.h) from the vertices s (x,
/// y px) and their vertex_first_row vrow; for each group of rows, each lane picks its row's two
/// active edges by blending the edges' figures, so a group's crossings, edge parameters, order
/// and spans are a few vector operations and five four-lane divisions, whatever its rows (the
/// faces of a fine mesh cover one to three rows). Every lane performs the walker's operations
/// on its row. visit(r0, rows, lanes) for each group of `rows` <= 4 rows from r0. False, with
/// nothing visited, when a vertex's x or y is not finite (the walker drops such edges).
template <class Visit>
[[gnu::always_inline]] inline bool walk_triangle_lanes(const glm::dvec3& s0, const glm::dvec3& s1,
                                                       const glm::dvec3& s2, int row0, int row1,
                                                       int row2, int y0, int y1, int width,
                                                       Visit&& visit) {
    const glm::dvec3* const s[3] = {&s0, &s1, &s2};
    const int vrow[3] = {row0, row1, row2};
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(s[k]->x) || !std::isfinite(s[k]->y)) return false;
    ScanEdge e[3];
    int lo = y1, hi = y0;
    for (int k = 0; k < 3; ++k) {
        const int k1 = k == 2 ? 0 : k + 1;
        // A horizontal edge has first == end (one y, one row): never active.
        e[k] = scan_edge(s[k]->x, s[k]->y, s[k1]->x, s[k1]->y, vrow[k], vrow[k1],
                         static_cast<std::uint32_t>(k));
        if (e[k].first < e[k].end) {
            lo = std::min(lo, e[k].first);
            hi = std::max(hi, e[k].end);
        }
    }
    lo = std::max(lo, y0);
    hi = std::min(hi, y1);
    if (lo >= hi) return true;
    EdgeLanes E[3];
    for (int k = 0; k < 3; ++k)
        E[k] = {_mm256_set1_pd(e[k].x0),  _mm256_set1_pd(e[k].y0),
                _mm256_set1_pd(e[k].dx),  _mm256_set1_pd(e[k].dy),
                _mm256_set1_pd(e[k].yk),  _mm256_set1_pd(e[k].dyk),
                _mm256_set1_pd(static_cast<double>(e[k].first)),
                _mm256_set1_pd(static_cast<double>(e[k].end))};
    const __m256d iota = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
    for (int r0 = lo; r0 < hi; r0 += 4) {
        RowLanes q;
        const __m256d row = _mm256_set1_pd(static_cast<double>(r0)) + iota;
        const __m256d y = row + 0.5;  // exact
        // Edge k is active on rows [first, end). On a row of [lo, hi) exactly two are (edge k's
        // rows are those between its end rows, and around a triangle every row lies between
        // the rows of 0 or 2 of its edges).
        q.m0 = _mm256_and_pd(_mm256_cmp_pd(E[0].first, row, _CMP_LE_OQ),
                             _mm256_cmp_pd(row, E[0].end, _CMP_LT_OQ));
        q.m2 = _mm256_and_pd(_mm256_cmp_pd(E[2].first, row, _CMP_LE_OQ),
                             _mm256_cmp_pd(row, E[2].end, _CMP_LT_OQ));
        const auto a = [&](__m256d EdgeLanes::*f) {
            return _mm256_blendv_pd(E[1].*f, E[0].*f, q.m0);
        };
        const auto b = [&](__m256d EdgeLanes::*f) {
            return _mm256_blendv_pd(E[1].*f, E[2].*f, q.m2);
        };
        q.xa = a(&EdgeLanes::x0) + (y - a(&EdgeLanes::y0)) * a(&EdgeLanes::dx) / a(&EdgeLanes::dy);
        q.xb = b(&EdgeLanes::x0) + (y - b(&EdgeLanes::y0)) * b(&EdgeLanes::dx) / b(&EdgeLanes::dy);
        q.ta = (y - a(&EdgeLanes::yk)) / a(&EdgeLanes::dyk);
        q.tb = (y - b(&EdgeLanes::yk)) / b(&EdgeLanes::dyk);
        q.swap = _mm256_cmp_pd(q.xa, q.xb, _CMP_GT_OQ);
        q.xl = _mm256_blendv_pd(q.xa, q.xb, q.swap);
        q.xr = _mm256_blendv_pd(q.xb, q.xa, q.swap);
        q.x0 = first_centres4i(q.xl, width);
        q.x1 = first_centres4i(q.xr, width);
        const __m256d w = q.xr - q.xl;
        q.inv = _mm256_and_pd(_mm256_cmp_pd(w, _mm256_setzero_pd(), _CMP_GT_OQ),
                              _mm256_set1_pd(1.0) / w);
        visit(r0, std::min(4, hi - r0), q);
    }
    return true;
}

/// Four rows of a triangle's walk, left crossing first: for row r0 + j, the crossings xl[j],
/// xr[j] of edges kl[j], kr[j] at edge parameters tl[j], tr[j], the span [x0[j], x1[j]) and
/// inv[j] = (xr − xl > 0 ? 1 / (xr − xl) : 0).
struct RowQuad {
    alignas(32) double c[4][4];  // row j: (xl, xr, tl, tr)
    int kl[4], kr[4];
    std::array<int, 4> x0, x1;
    alignas(32) double inv[4];
};

/// walk_triangle_lanes with each group's rows written out row by row (RowQuad): visit(r0, rows,
/// quad); the rows j >= `rows` of the quad are not set.
template <class Visit>
[[gnu::always_inline]] inline bool walk_triangle4(const glm::dvec3& a, const glm::dvec3& b,
                                                  const glm::dvec3& c, int va, int vb, int vc,
                                                  int y0, int y1, int width, Visit&& visit) {
    RowQuad quad;
    return walk_triangle_lanes(a, b, c, va, vb, vc, y0, y1, width,
                               [&](int r0, int rows, const RowLanes& q) {
        const __m256d tl = _mm256_blendv_pd(q.ta, q.tb, q.swap);
        const __m256d tr = _mm256_blendv_pd(q.tb, q.ta, q.swap);
        // (xl, xr, tl, tr) of four rows transposed to four rows of (xl, xr, tl, tr).
        const __m256d lo_x = _mm256_unpacklo_pd(q.xl, q.xr), hi_x = _mm256_unpackhi_pd(q.xl, q.xr);
        const __m256d lo_t = _mm256_unpacklo_pd(tl, tr), hi_t = _mm256_unpackhi_pd(tl, tr);
        _mm256_store_pd(quad.c[0], _mm256_permute2f128_pd(lo_x, lo_t, 0x20));
        _mm256_store_pd(quad.c[1], _mm256_permute2f128_pd(hi_x, hi_t, 0x20));
        _mm256_store_pd(quad.c[2], _mm256_permute2f128_pd(lo_x, lo_t, 0x31));
        _mm256_store_pd(quad.c[3], _mm256_permute2f128_pd(hi_x, hi_t, 0x31));
        const int m0 = _mm256_movemask_pd(q.m0), m2 = _mm256_movemask_pd(q.m2);
        const int swap = _mm256_movemask_pd(q.swap);
        for (int j = 0; j < 4; ++j) {
            const int ea = ((m0 >> j) & 1) != 0 ? 0 : 1;
            const int eb = ((m2 >> j) & 1) != 0 ? 2 : 1;
            quad.kl[j] = ((swap >> j) & 1) != 0 ? eb : ea;
            quad.kr[j] = ea + eb - quad.kl[j];
        }
        _mm_storeu_si128(reinterpret_cast<__m128i*>(quad.x0.data()), q.x0);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(quad.x1.data()), q.x1);
        _mm256_store_pd(quad.inv, q.inv);
        visit(r0, rows, quad);
    });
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

/// For a four-bit lane mask, the numbers of its set lanes in order (the rest 0).
constexpr std::array<std::array<int, 4>, 16> kPackedLanes = [] {
    std::array<std::array<int, 4>, 16> m{};
    for (int bits = 0; bits < 16; ++bits) {
        int n = 0;
        for (int k = 0; k < 4; ++k)
            if ((bits & (1 << k)) != 0) m[static_cast<std::size_t>(bits)][static_cast<std::size_t>(n++)] = k;
    }
    return m;
}();

}  // namespace

namespace avx2 {

bool triangle_rows(const glm::dvec3* s, const int* vrow, int y0, int y1, int width,
                   std::vector<TriangleRow>& out) {
    out.clear();
    return walk_triangle4(s[0], s[1], s[2], vrow[0], vrow[1], vrow[2], y0, y1, width,
                          [&](int r0, int rows, const RowQuad& q) {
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

/// The helpers of FaceShader's four-lane loops that read its state.
struct FaceShaderAvx2 {
    /// Gouraud (gamma 1) or flat pixels [x0, x1) of a row, four at a time without a branch per
    /// pixel: per lane the scalar loop's s, z, depth test, colour a + s·da (Gouraud) and
    /// q(v, 1.0) (quantize4_unsaturated, then packed with saturation), written through masks: the quad's four depths and its 12 bytes
    /// read, the nearer lanes blended in, all written back. xl, inv, zl, dz, a[c], da[c]: the
    /// row's figures in every lane; flat_bytes: flat's colour in the quad's four pixels.
    /// Returns the pixels written. Precondition: x1 + 3 <= width, so the four depths and 12
    /// bytes of every quad lie in the row (a row belongs to one band, so no other thread writes
    /// them).
    template <bool kFlat>
    [[gnu::always_inline]] static inline std::int64_t masked_quads(
        int x0, int x1, __m256d centre0, __m256d end, __m256d xl, __m256d inv, __m256d zl,
        __m256d dz, const __m256d* a, const __m256d* da, __m128i flat_bytes, double* depth,
        std::uint8_t* rgb) {
        const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
        // The pixel centres i + k + 0.5, stepped by 4 (exact values; centre0 = x0 + 0.5); lane
        // k of the quad at i is inside the span when its centre is below end = x1 + 0.5
        // (i + k < x1).
        __m256d centre = _mm256_set_pd(3.0, 2.0, 1.0, 0.0) + centre0;
        std::int64_t shaded = 0;
        for (int i = x0; i < x1; i += 4, centre = centre + 4.0) {
            const __m256d t = (centre - xl) * inv;
            // std::clamp(t, 0.0, 1.0): max and min return their second operand when either is
            // NaN or both are zeros, so NaN and −0 pass as the clamp passes them.
            const __m256d s = _mm256_min_pd(one, _mm256_max_pd(zero, t));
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
            __m128i bytes = flat_bytes;
            if constexpr (!kFlat) {
                __m128i q[3];
                for (int j = 0; j < 3; ++j) q[j] = quantize4_unsaturated(a[j] + s * da[j]);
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
        return shaded;
    }

    /// triangle_avx2 for Gouraud and flat: walk_triangle_lanes' groups of rows, and in each
    /// group the depth and colours at both crossings of four rows at once: per lane at_crossing's
    /// z_k + t·(z_k1 − z_k) (and r, g, b) of the row's edges, each edge's differences taken once
    /// per triangle (the same subtraction); the group stored in the row batch (shade_rows shades
    /// it later, in order). s0..s2: the vertices (x, y px, z ndc), row0..row2 their vertex_first_row, c0..c2 their
    /// intensities (Gouraud; unread for flat).
    template <bool kFlat>
    [[gnu::always_inline]] static inline bool gouraud_or_flat_triangle(
        FaceShader& sh, const glm::dvec3& s0, const glm::dvec3& s1, const glm::dvec3& s2,
        int row0, int row1, int row2, const double* c0, const double* c1, const double* c2,
        int width) {
        constexpr int kValues = kFlat ? 1 : 4;  // z (and r, g, b)
        const glm::dvec3* const s[3] = {&s0, &s1, &s2};
        const double* const colour[3] = {c0, c1, c2};
        // Vertex k's values and edge k's differences to vertex k + 1, each in every lane.
        __m256d v[3][kValues], d[3][kValues];
        for (int k = 0; k < 3; ++k) {
            v[k][0] = _mm256_set1_pd(s[k]->z);
            if constexpr (!kFlat)
                for (int c = 1; c < 4; ++c) v[k][c] = _mm256_set1_pd(colour[k][c - 1]);
        }
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < kValues; ++c) d[k][c] = v[k == 2 ? 0 : k + 1][c] - v[k][c];
        __m128i flat = _mm_setzero_si128();
        if constexpr (kFlat) {
            const Rgb8 c = sh.face_->flat;
            flat = _mm_set1_epi32(c[0] | (c[1] << 8) | (c[2] << 16));
        }
        RowBatch& b = sh.batch_;
        std::uint8_t* const image = sh.image_.rgb.data();
        const int fw = sh.frame_.width;
        return walk_triangle_lanes(s0, s1, s2, row0, row1, row2, sh.y0_, sh.y1_, width,
                                   [&](int r0, int rows, const RowLanes& q)
                                       __attribute__((always_inline)) {
            const int n = b.slots;  // a multiple of 4: the slots are aligned
            for (int c = 0; c < kValues; ++c) {
                const __m256d va = _mm256_blendv_pd(v[1][c], v[0][c], q.m0) +
                                   q.ta * _mm256_blendv_pd(d[1][c], d[0][c], q.m0);
                const __m256d vb = _mm256_blendv_pd(v[1][c], v[2][c], q.m2) +
                                   q.tb * _mm256_blendv_pd(d[1][c], d[2][c], q.m2);
                const __m256d l = _mm256_blendv_pd(va, vb, q.swap);
                _mm256_store_pd(b.v[c] + n, l);
                _mm256_store_pd(b.d[c] + n, _mm256_blendv_pd(vb, va, q.swap) - l);
            }
            _mm256_store_pd(b.xl + n, q.xl);
            _mm256_store_pd(b.inv + n, q.inv);
            _mm256_store_pd(b.c0 + n, _mm256_cvtepi32_pd(q.x0) + 0.5);
            _mm256_store_pd(b.c1 + n, _mm256_cvtepi32_pd(q.x1) + 0.5);
            _mm_store_si128(reinterpret_cast<__m128i*>(b.x0 + n), q.x0);
            _mm_store_si128(reinterpret_cast<__m128i*>(b.x1 + n), q.x1);
            _mm_store_si128(reinterpret_cast<__m128i*>(b.y + n),
                            _mm_add_epi32(_mm_set1_epi32(r0), _mm_setr_epi32(0, 1, 2, 3)));
            if constexpr (kFlat) _mm_store_si128(reinterpret_cast<__m128i*>(b.flat + n), flat);
            // The image bytes the rows will read and write, fetched while the batch fills (the
            // image is not in the cache at the band's start; the depth rows are, just cleared).
            for (int j = 0; j < rows; ++j)
                _mm_prefetch(reinterpret_cast<const char*>(
                                 image + (static_cast<std::ptrdiff_t>(r0 + j) * fw + b.x0[n + j]) * 3),
                             _MM_HINT_T0);
            // The slots of the group's rows with pixels (j < rows, x0 < x1), packed in order.
            const int with_pixels =
                _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(q.x1, q.x0))) & ((1 << rows) - 1);
            _mm_storeu_si128(reinterpret_cast<__m128i*>(b.row + b.rows),
                             _mm_add_epi32(_mm_set1_epi32(n),
                                           _mm_loadu_si128(reinterpret_cast<const __m128i*>(
                                               kPackedLanes[static_cast<std::size_t>(with_pixels)].data()))));
            b.rows += __builtin_popcount(static_cast<unsigned>(with_pixels));
            b.slots = n + 4;
            if (b.slots == RowBatch::kSlots) sh.flush_rows();
        });
    }

    /// The batched rows' pixels as shade_pixels shades them, in the order they were walked:
    /// masked_quads where a quad fits in the row and gamma is 1, else the span loops.
    template <bool kFlat>
    static void shade_rows(FaceShader& sh) {
        RowBatch& b = sh.batch_;
        const double gamma = sh.frame_.options->gamma;
        const bool quads = kFlat || gamma == 1.0;
        const int fw = sh.frame_.width;
        double* const band_depth = sh.depth_.data();
        const int band_y0 = sh.y0_;
        std::uint8_t* const image = sh.image_.rgb.data();
        std::int64_t filled = 0, shaded = 0;
        for (int r = 0; r < b.rows; ++r) {
            const int i = b.row[r];
            const int x0 = b.x0[i], x1 = b.x1[i], y = b.y[i];
            filled += x1 - x0;
            double* depth = band_depth + static_cast<std::ptrdiff_t>(y - band_y0) * fw;
            std::uint8_t* rgb = image + static_cast<std::ptrdiff_t>(y) * fw * 3;
            if (quads && x1 <= fw - 3) {
                __m256d a[3], da[3];
                __m128i flat_bytes = _mm_setzero_si128();
                if constexpr (kFlat)
                    flat_bytes = _mm_shuffle_epi8(
                        _mm_cvtsi32_si128(b.flat[i]),
                        _mm_setr_epi8(0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, -1, -1, -1, -1));
                else
                    for (int c = 0; c < 3; ++c) {
                        a[c] = _mm256_broadcast_sd(b.v[c + 1] + i);
                        da[c] = _mm256_broadcast_sd(b.d[c + 1] + i);
                    }
                shaded += masked_quads<kFlat>(
                    x0, x1, _mm256_broadcast_sd(b.c0 + i), _mm256_broadcast_sd(b.c1 + i),
                    _mm256_broadcast_sd(b.xl + i), _mm256_broadcast_sd(b.inv + i),
                    _mm256_broadcast_sd(b.v[0] + i), _mm256_broadcast_sd(b.d[0] + i), a, da,
                    flat_bytes, depth, rgb);
                continue;
            }
            const SpanRow row{x0, x1, b.xl[i], b.inv[i], b.v[0][i], b.d[0][i], depth, rgb, gamma};
            if constexpr (kFlat) {
                const int c = b.flat[i];
                shaded += flat_span<Lane1>(row, Rgb8{static_cast<std::uint8_t>(c),
                                                     static_cast<std::uint8_t>(c >> 8),
                                                     static_cast<std::uint8_t>(c >> 16)});
            } else {
                const std::array<double, kMaxAttributes> al{b.v[1][i], b.v[2][i], b.v[3][i]};
                const std::array<double, kMaxAttributes> da{b.d[1][i], b.d[2][i], b.d[3][i]};
                if (x1 - x0 >= 4)
                    shaded += gouraud_span<Lane4>(row, al, da);
                else
                    shaded += gouraud_span<Lane1>(row, al, da);
            }
        }
        b.slots = b.rows = 0;
        sh.filled_ += filled;
        sh.shaded_ += shaded;
    }
    /// triangle_avx2's Phong rows: vertices a, b, c (x, y px, z ndc) with first rows va, vb, vc,
    /// and vertex k's attributes and depth as pa[k] = (x, y, z, nx), pb[k] = (ny, nz, depth, 0).
    [[gnu::always_inline]] static inline bool phong_triangle(FaceShader& sh, const glm::dvec3& a,
                                                             const glm::dvec3& b,
                                                             const glm::dvec3& c, int va, int vb,
                                                             int vc, const __m256d* pa,
                                                             const __m256d* pb, int width) {
        const double gamma = sh.frame_.options->gamma;
        // Edge k's differences to vertex k + 1 (at_crossing's a1 − a0).
        __m256d ea[3], eb[3];
        for (int k = 0; k < 3; ++k) {
            const int k1 = k == 2 ? 0 : k + 1;
            ea[k] = pa[k1] - pa[k];
            eb[k] = pb[k1] - pb[k];
        }
        const std::size_t fw = static_cast<std::size_t>(sh.frame_.width);
        return walk_triangle4(a, b, c, va, vb, vc, sh.y0_, sh.y1_, width,
                              [&](int r0, int rows, const RowQuad& q)
                                  __attribute__((always_inline)) {
            const std::array<int, 4>& ix0 = q.x0;
            const std::array<int, 4>& ix1 = q.x1;
            // A crossing's position, normal and depth as two four-lane values (x, y, z, nx)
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
                const std::array<double, kMaxAttributes> al{lv[0], lv[1], lv[2],
                                                            lv[3], lv[4], lv[5]};
                const std::array<double, kMaxAttributes> da{dv[0], dv[1], dv[2],
                                                            dv[3], dv[4], dv[5]};
                const int y = r0 + j;
                sh.filled_ += ix1[j] - ix0[j];
                // The row's first image bytes, fetched for writing now: the queue writes them at
                // its flush, up to 128 pixels later (the image is not in the cache at a band's
                // start).
                std::uint8_t* rgb = sh.image_.rgb.data() + static_cast<std::size_t>(y) * fw * 3;
                __builtin_prefetch(rgb + static_cast<std::size_t>(ix0[j]) * 3, 1);
                const SpanRow row{ix0[j], ix1[j], q.c[j][0], q.inv[j], lv[6], dv[6],
                                  sh.depth_.data() + static_cast<std::size_t>(y - sh.y0_) * fw,
                                  rgb, gamma};
                sh.shaded_ += phong_span_queued<Lane4, Lane16>(row, al, da, *sh.kernel_,
                                                              sh.face_normal_, sh.queue_);
            }
        });
    }
};

void FaceShader::flush_rows() {
    if (frame_.options->shading == Shading::kFlat)
        FaceShaderAvx2::shade_rows<true>(*this);
    else
        FaceShaderAvx2::shade_rows<false>(*this);
}

/// walk_face_rows + span() of a triangle (the band's usual face) in this band: walk_triangle4's
/// rows, shaded as span() shades them. s: the vertices (x, y px, z ndc), vrow their
/// vertex_first_row, attr their attributes (stride each). False, with nothing drawn, when a
/// vertex's x or y is not finite (walk_face_rows skips such edges).
bool FaceShader::triangle_avx2(const glm::dvec3* s, const int* vrow,
                                              const double* attr, int width) {
    const std::size_t stride = frame_.stride;
    // Gouraud and flat: their own walk (FaceShaderAvx2::gouraud_or_flat_triangle).
    const Shading shading = frame_.options->shading;
    const bool gouraud_or_flat = shading != Shading::kPhong;
    if (gouraud_or_flat)
        return shading == Shading::kFlat
                   ? FaceShaderAvx2::gouraud_or_flat_triangle<true>(
                         *this, s[0], s[1], s[2], vrow[0], vrow[1], vrow[2], nullptr, nullptr,
                         nullptr, width)
                   : FaceShaderAvx2::gouraud_or_flat_triangle<false>(
                         *this, s[0], s[1], s[2], vrow[0], vrow[1], vrow[2], attr,
                         attr + stride, attr + 2 * stride, width);
    // Phong: vertex k's attributes and depth as (x, y, z, nx), (ny, nz, depth, 0).
    __m256d pa[3], pb[3];
    for (int k = 0; k < 3; ++k) {
        const double* a = attr + static_cast<std::size_t>(k) * stride;
        pa[k] = _mm256_loadu_pd(a);
        pb[k] = _mm256_set_pd(0.0, s[k].z, a[5], a[4]);
    }
    return FaceShaderAvx2::phong_triangle(*this, s[0], s[1], s[2], vrow[0], vrow[1], vrow[2], pa,
                                          pb, width);
}

bool FaceShader::indexed_triangle_avx2(const Vertices& vertices, const World& world,
                                       const std::uint32_t* v, int width) {
    const glm::dvec3* screen = vertices.screen.data();
    const int* row = vertices.row.data();
    const glm::dvec3 &a = screen[v[0]], &b = screen[v[1]], &c = screen[v[2]];
    switch (frame_.options->shading) {
        case Shading::kFlat:
            return FaceShaderAvx2::gouraud_or_flat_triangle<true>(
                *this, a, b, c, row[v[0]], row[v[1]], row[v[2]], nullptr, nullptr, nullptr, width);
        case Shading::kGouraud: {
            const glm::dvec3* colour = vertices.color.data();
            return FaceShaderAvx2::gouraud_or_flat_triangle<false>(
                *this, a, b, c, row[v[0]], row[v[1]], row[v[2]], &colour[v[0]].r,
                &colour[v[1]].r, &colour[v[2]].r, width);
        }
        case Shading::kPhong:
            break;
    }
    // Phong: vertex k's attributes and depth as (x, y, z, nx), (ny, nz, depth, 0).
    __m256d pa[3], pb[3];
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3 &p = world.position[v[k]], &n = world.normal[v[k]];
        pa[k] = _mm256_set_pd(n.x, p.z, p.y, p.x);
        pb[k] = _mm256_set_pd(0.0, screen[v[k]].z, n.z, n.y);
    }
    return FaceShaderAvx2::phong_triangle(*this, a, b, c, row[v[0]], row[v[1]], row[v[2]], pa,
                                          pb, width);
}

}  // namespace shadelab::core::pipeline

#endif
