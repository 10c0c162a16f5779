/// \file
/// The four-lane (AVX2) loops of the geometry stages: world space's vertex transform, the face
/// stage's Newell vectors, winding and flags of four triangles, and flat shading's centroids and
/// unit normals. Compiled with -mavx2 like render_avx2.cpp (core/render/CMakeLists.txt), and
/// like it each lane performs the portable loop's operations in the same order (no FMA), so
/// the bytes do not depend on the path; nothing here runs unless the render's SIMD choice is
/// Simd::kAvx2. Only intrinsics and this file's own functions are called here, so no inline
/// function of a header gets an AVX2 copy that the linker could pick for the portable callers.

#include "core/render/avx2_paths.h"

#if defined(__x86_64__) && defined(__GNUC__)

#include <immintrin.h>

#include <limits>

namespace shadelab::core::pipeline::avx2 {

namespace {

/// Component j of four dvec3, one lane each.
[[gnu::always_inline]] inline __m256d lanes_of(const glm::dvec3& a, const glm::dvec3& b,
                                               const glm::dvec3& c, const glm::dvec3& d, int j) {
    return _mm256_set_pd(d[j], c[j], b[j], a[j]);
}

/// Writes four lanes x, y, z as four dvec3.
[[gnu::always_inline]] inline void store_vec3(__m256d x, __m256d y, __m256d z, glm::dvec3* out) {
    alignas(32) double lx[4], ly[4], lz[4];
    _mm256_store_pd(lx, x);
    _mm256_store_pd(ly, y);
    _mm256_store_pd(lz, z);
    for (int k = 0; k < 4; ++k) out[k] = {lx[k], ly[k], lz[k]};
}

static_assert(sizeof(glm::dvec3) == 3 * sizeof(double), "dvec3 arrays are packed doubles");

/// Four consecutive dvec3 (12 doubles from p) as their x, y and z lanes: three loads and five
/// shuffles instead of twelve loads.
[[gnu::always_inline]] inline void load_soa(const glm::dvec3* p, __m256d& x, __m256d& y,
                                            __m256d& z) {
    const double* d = &p[0].x;
    const __m256d a = _mm256_loadu_pd(d);      // x0 y0 z0 x1
    const __m256d b = _mm256_loadu_pd(d + 4);  // y1 z1 x2 y2
    const __m256d c = _mm256_loadu_pd(d + 8);  // z2 x3 y3 z3
    const __m256d m1 = _mm256_blend_pd(a, b, 0b1100);          // x0 y0 x2 y2
    const __m256d m2 = _mm256_permute2f128_pd(a, c, 0x21);     // z0 x1 z2 x3
    const __m256d m3 = _mm256_blend_pd(b, c, 0b1100);          // y1 z1 y3 z3
    x = _mm256_shuffle_pd(m1, m2, 0b1010);
    y = _mm256_shuffle_pd(m1, m3, 0b0101);
    z = _mm256_shuffle_pd(m2, m3, 0b1010);
}

/// The inverse of load_soa: lanes x, y, z stored as four consecutive dvec3.
[[gnu::always_inline]] inline void store_aos(__m256d x, __m256d y, __m256d z, glm::dvec3* p) {
    double* d = &p[0].x;
    const __m256d m1 = _mm256_shuffle_pd(x, y, 0b0000);  // x0 y0 x2 y2
    const __m256d m2 = _mm256_shuffle_pd(z, x, 0b1010);  // z0 x1 z2 x3
    const __m256d m3 = _mm256_shuffle_pd(y, z, 0b1111);  // y1 z1 y3 z3
    _mm256_storeu_pd(d, _mm256_permute2f128_pd(m1, m2, 0x20));
    _mm256_storeu_pd(d + 4, _mm256_blend_pd(m3, m1, 0b1100));
    _mm256_storeu_pd(d + 8, _mm256_permute2f128_pd(m2, m3, 0x31));
}

/// normalized_or_zero (world.h) of four vectors: zero where |v|² = (x·x + y·y) + z·z is not a
/// positive finite number, else v · (1 / sqrt(|v|²)). `ok`: the lanes that were normalized.
[[gnu::always_inline]] inline void normalize4(__m256d& x, __m256d& y, __m256d& z, __m256d& ok) {
    const __m256d len2 = (x * x + y * y) + z * z;
    ok = _mm256_and_pd(_mm256_cmp_pd(len2, _mm256_setzero_pd(), _CMP_GT_OQ),
                       _mm256_cmp_pd(len2, _mm256_set1_pd(std::numeric_limits<double>::infinity()),
                                     _CMP_LT_OQ));
    const __m256d inv = _mm256_set1_pd(1.0) / _mm256_sqrt_pd(len2);
    x = _mm256_and_pd(ok, x * inv);
    y = _mm256_and_pd(ok, y * inv);
    z = _mm256_and_pd(ok, z * inv);
}

}  // namespace

std::size_t transform_quads(const glm::dmat4& m, const glm::dmat3& normal_from_model,
                            const glm::dvec3* position, const glm::dvec3* normal,
                            std::size_t begin, std::size_t end, glm::dvec3* world_position,
                            glm::dvec3* world_normal, bool& zero_normal) {
    const __m256d one = _mm256_set1_pd(1.0);
    int zero_bits = 0;
    std::size_t v = begin;
    for (; v + 4 <= end; v += 4) {
        __m256d x, y, z;
        load_soa(position + v, x, y, z);
        __m256d w[3];
        for (int i = 0; i < 3; ++i)
            w[i] = (_mm256_set1_pd(m[0][i]) * x + _mm256_set1_pd(m[1][i]) * y) +
                   (_mm256_set1_pd(m[2][i]) * z + _mm256_set1_pd(m[3][i]) * one);
        store_aos(w[0], w[1], w[2], world_position + v);
        if (normal == nullptr) continue;
        __m256d nx, ny, nz;
        load_soa(normal + v, nx, ny, nz);
        // GLM's dmat3 · dvec3: row i is (m[0][i]·x + m[1][i]·y) + m[2][i]·z.
        __m256d n[3];
        for (int i = 0; i < 3; ++i)
            n[i] = (_mm256_set1_pd(normal_from_model[0][i]) * nx +
                    _mm256_set1_pd(normal_from_model[1][i]) * ny) +
                   _mm256_set1_pd(normal_from_model[2][i]) * nz;
        __m256d ok;
        normalize4(n[0], n[1], n[2], ok);
        zero_bits |= ~_mm256_movemask_pd(ok) & 0xf;
        store_aos(n[0], n[1], n[2], world_normal + v);
    }
    zero_normal = zero_bits != 0;
    return v;
}

void face_quad(const glm::dvec3* position, const glm::dvec3* screen, const std::uint8_t* flags,
               const std::uint32_t* idx, FaceQuad& out) {
    // Newell's vector, newell_triangle's sums in its order: n = 0, then n += edge (0,1), (1,2),
    // (2,0).
    __m256d p[3][3];  // vertex k of the four triangles, coordinate j
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            p[k][j] = lanes_of(position[idx[k]], position[idx[3 + k]], position[idx[6 + k]],
                               position[idx[9 + k]], j);
    __m256d nx = _mm256_setzero_pd(), ny = nx, nz = nx;
    for (int k = 0; k < 3; ++k) {
        const int k1 = k == 2 ? 0 : k + 1;
        const __m256d* a = p[k];
        const __m256d* b = p[k1];
        nx = nx + (a[1] - b[1]) * (a[2] + b[2]);
        ny = ny + (a[2] - b[2]) * (a[0] + b[0]);
        nz = nz + (a[0] - b[0]) * (a[1] + b[1]);
    }
    _mm256_store_pd(out.newell[0], nx);
    _mm256_store_pd(out.newell[1], ny);
    _mm256_store_pd(out.newell[2], nz);
    // degenerate_newell: |n|² = (x·x + y·y) + z·z not a positive finite number.
    const __m256d len2 = (nx * nx + ny * ny) + nz * nz;
    const __m256d fine =
        _mm256_and_pd(_mm256_cmp_pd(len2, _mm256_setzero_pd(), _CMP_GT_OQ),
                      _mm256_cmp_pd(len2, _mm256_set1_pd(std::numeric_limits<double>::infinity()),
                                    _CMP_LT_OQ));
    out.degenerate = ~_mm256_movemask_pd(fine) & 0xf;
    // The winding in pixels, the face stage's unrolled sum: area2 = 0, then area2 −= a.x·b.y −
    // b.x·a.y over the edges (a, b), (b, d), (d, a); and whether a y is NaN.
    __m256d sx[3], sy[3];
    for (int k = 0; k < 3; ++k) {
        sx[k] = lanes_of(screen[idx[k]], screen[idx[3 + k]], screen[idx[6 + k]], screen[idx[9 + k]], 0);
        sy[k] = lanes_of(screen[idx[k]], screen[idx[3 + k]], screen[idx[6 + k]], screen[idx[9 + k]], 1);
    }
    __m256d area2 = _mm256_setzero_pd();
    for (int k = 0; k < 3; ++k) {
        const int k1 = k == 2 ? 0 : k + 1;
        area2 = area2 - (sx[k] * sy[k1] - sx[k1] * sy[k]);
    }
    out.back = _mm256_movemask_pd(_mm256_cmp_pd(area2, _mm256_setzero_pd(), _CMP_LT_OQ));
    const __m256d nan_y = _mm256_or_pd(
        _mm256_or_pd(_mm256_cmp_pd(sy[0], sy[0], _CMP_UNORD_Q), _mm256_cmp_pd(sy[1], sy[1], _CMP_UNORD_Q)),
        _mm256_cmp_pd(sy[2], sy[2], _CMP_UNORD_Q));
    out.nan_y = _mm256_movemask_pd(nan_y);
    for (int t = 0; t < 4; ++t)
        out.flags[t] = static_cast<std::uint8_t>(flags[idx[3 * t]] & flags[idx[3 * t + 1]] &
                                                 flags[idx[3 * t + 2]]);
}

void flat_quad(const glm::dvec3* sum, const double* count, const glm::dvec3* newell,
               glm::dvec3* point, glm::dvec3* normal) {
    const __m256d c = _mm256_loadu_pd(count);
    store_vec3(lanes_of(sum[0], sum[1], sum[2], sum[3], 0) / c,
               lanes_of(sum[0], sum[1], sum[2], sum[3], 1) / c,
               lanes_of(sum[0], sum[1], sum[2], sum[3], 2) / c, point);
    __m256d x = lanes_of(newell[0], newell[1], newell[2], newell[3], 0);
    __m256d y = lanes_of(newell[0], newell[1], newell[2], newell[3], 1);
    __m256d z = lanes_of(newell[0], newell[1], newell[2], newell[3], 2);
    __m256d ok;
    normalize4(x, y, z, ok);
    store_vec3(x, y, z, normal);
}

}  // namespace shadelab::core::pipeline::avx2

#endif
