#pragma once
/// \file
/// Lane types: one value of kWidth doubles on which the arithmetic of the illumination model and
/// the span loops acts lane by lane (OpenImageIO's `simd.h` idea: the algorithm is written once,
/// over the lane type, and instantiated per width). Each lane's +, −, ×, ÷ and square root is
/// the IEEE operation on that lane alone, and core is compiled without floating-point
/// contraction, so a lane computes bit for bit what the one-lane code computes with the same
/// operations in the same order: every width gives the same bytes.
///
/// - Lane1: one double, the reference (plain scalar code once inlined);
/// - Lane2: two doubles (one SSE2 register: the x86-64 baseline; GCC vectors elsewhere);
/// - Lane4: four doubles (one AVX2 register), defined only where the file including this header
///   is compiled for AVX2 (core/render/render_avx2.cpp);
/// - Lane8: eight doubles (two AVX2 registers, two independent halves), likewise; the model's
///   operations only;
/// - Lane16: sixteen doubles (two Lane8: four independent chains), likewise (the Phong queue's
///   flush).
///
/// This is the only header with intrinsics; the model's header (illumination.h) has none. Every
/// function here is always inlined, so no out-of-line copy compiled for AVX2 can stand in for
/// one compiled for the baseline.
///
/// Operations (found by argument-dependent lookup from the templates written over a lane type L):
/// L(double) (every lane), + − × ÷ and unary −, sqrt(L), less / equal / greater_equal (masks),
/// mask_and, select(m, a, b) (a where m, else b), bits(m) (bit k set when lane k is),
/// L::kAll (every bit), get(v, k), truncate(v) (to int, per lane); L::iota(i) (lane k: i + k),
/// L::load(p), v.store(p), L::load_depth(p, count) (count lanes from p, the others −∞).

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#define SHADELAB_LANE [[gnu::always_inline]] inline

namespace shadelab::core {

// ---- One lane ----------------------------------------------------------------------------

struct Mask1 {
    bool v;
};
struct Lane1 {
    static constexpr int kWidth = 1;
    static constexpr int kAll = 1;
    double v;
    Lane1() = default;
    constexpr Lane1(double x) : v(x) {}  // NOLINT(google-explicit-constructor): every lane
    /// Lane k holds i + k.
    [[gnu::always_inline]] static Lane1 iota(int i) { return static_cast<double>(i); }
    /// Lanes k < count from p[k], the others −∞ (count >= 1).
    [[gnu::always_inline]] static Lane1 load_depth(const double* p, int) { return p[0]; }
    [[gnu::always_inline]] static Lane1 load(const double* p) { return p[0]; }
    [[gnu::always_inline]] void store(double* p) const { p[0] = v; }
};
SHADELAB_LANE Lane1 operator+(Lane1 a, Lane1 b) { return a.v + b.v; }
SHADELAB_LANE Lane1 operator-(Lane1 a, Lane1 b) { return a.v - b.v; }
SHADELAB_LANE Lane1 operator*(Lane1 a, Lane1 b) { return a.v * b.v; }
SHADELAB_LANE Lane1 operator/(Lane1 a, Lane1 b) { return a.v / b.v; }
SHADELAB_LANE Lane1 operator-(Lane1 a) { return -a.v; }
SHADELAB_LANE Lane1 sqrt(Lane1 a) { return std::sqrt(a.v); }
SHADELAB_LANE Mask1 less(Lane1 a, Lane1 b) { return {a.v < b.v}; }
SHADELAB_LANE Mask1 equal(Lane1 a, Lane1 b) { return {a.v == b.v}; }
SHADELAB_LANE Mask1 greater_equal(Lane1 a, Lane1 b) { return {a.v >= b.v}; }
SHADELAB_LANE Mask1 mask_and(Mask1 a, Mask1 b) { return {a.v && b.v}; }
SHADELAB_LANE Lane1 select(Mask1 m, Lane1 a, Lane1 b) { return m.v ? a : b; }
SHADELAB_LANE int bits(Mask1 m) { return m.v ? 1 : 0; }
SHADELAB_LANE double get(Lane1 a, int) { return a.v; }
SHADELAB_LANE std::array<int, 1> truncate(Lane1 a) { return {static_cast<int>(a.v)}; }

// ---- Two lanes ---------------------------------------------------------------------------

/// Two doubles as one value (a GCC/Clang vector: one SSE2 register on x86-64).
using Double2 = double __attribute__((vector_size(16)));
#if defined(__SSE2__)
struct Mask2 {
    __m128d v;  ///< all bits of a lane set, or none (SSE2's compare masks)
};
#else
struct Mask2 {
    std::int64_t __attribute__((vector_size(16))) v;
};
#endif
struct Lane2 {
    static constexpr int kWidth = 2;
    static constexpr int kAll = 3;
    Double2 v;
    Lane2() = default;
    Lane2(double x) : v(Double2{x, x}) {}  // NOLINT(google-explicit-constructor): every lane
    explicit Lane2(Double2 x) : v(x) {}
    [[gnu::always_inline]] static Lane2 iota(int i) {
        return Lane2(Double2{static_cast<double>(i), static_cast<double>(i + 1)});
    }
    [[gnu::always_inline]] static Lane2 load_depth(const double* p, int count) {
        return Lane2(Double2{p[0], count > 1 ? p[1] : -std::numeric_limits<double>::infinity()});
    }
    [[gnu::always_inline]] static Lane2 load(const double* p) { return Lane2(Double2{p[0], p[1]}); }
    [[gnu::always_inline]] void store(double* p) const {
        p[0] = v[0];
        p[1] = v[1];
    }
};
SHADELAB_LANE Lane2 operator+(Lane2 a, Lane2 b) { return Lane2(a.v + b.v); }
SHADELAB_LANE Lane2 operator-(Lane2 a, Lane2 b) { return Lane2(a.v - b.v); }
SHADELAB_LANE Lane2 operator*(Lane2 a, Lane2 b) { return Lane2(a.v * b.v); }
SHADELAB_LANE Lane2 operator/(Lane2 a, Lane2 b) { return Lane2(a.v / b.v); }
SHADELAB_LANE Lane2 operator-(Lane2 a) { return Lane2(-a.v); }
#if defined(__SSE2__)
SHADELAB_LANE Lane2 sqrt(Lane2 a) { return Lane2(_mm_sqrt_pd(a.v)); }
SHADELAB_LANE Mask2 less(Lane2 a, Lane2 b) { return {_mm_cmplt_pd(a.v, b.v)}; }
SHADELAB_LANE Mask2 equal(Lane2 a, Lane2 b) { return {_mm_cmpeq_pd(a.v, b.v)}; }
SHADELAB_LANE Mask2 greater_equal(Lane2 a, Lane2 b) { return {_mm_cmpge_pd(a.v, b.v)}; }
SHADELAB_LANE Mask2 mask_and(Mask2 a, Mask2 b) { return {_mm_and_pd(a.v, b.v)}; }
SHADELAB_LANE Lane2 select(Mask2 m, Lane2 a, Lane2 b) {
    return Lane2(_mm_or_pd(_mm_and_pd(m.v, a.v), _mm_andnot_pd(m.v, b.v)));
}
SHADELAB_LANE int bits(Mask2 m) { return _mm_movemask_pd(m.v); }
SHADELAB_LANE std::array<int, 2> truncate(Lane2 a) {
    const __m128i t = _mm_cvttpd_epi32(a.v);
    return {_mm_cvtsi128_si32(t), _mm_cvtsi128_si32(_mm_srli_si128(t, 4))};
}
#else
SHADELAB_LANE Lane2 sqrt(Lane2 a) { return Lane2(Double2{std::sqrt(a.v[0]), std::sqrt(a.v[1])}); }
SHADELAB_LANE Mask2 less(Lane2 a, Lane2 b) { return {a.v < b.v}; }
SHADELAB_LANE Mask2 equal(Lane2 a, Lane2 b) { return {a.v == b.v}; }
SHADELAB_LANE Mask2 greater_equal(Lane2 a, Lane2 b) { return {a.v >= b.v}; }
SHADELAB_LANE Mask2 mask_and(Mask2 a, Mask2 b) { return {a.v & b.v}; }
SHADELAB_LANE Lane2 select(Mask2 m, Lane2 a, Lane2 b) {
    using Bits = decltype(m.v);
    return Lane2(std::bit_cast<Double2>((std::bit_cast<Bits>(a.v) & m.v) |
                                        (std::bit_cast<Bits>(b.v) & ~m.v)));
}
SHADELAB_LANE int bits(Mask2 m) { return (m.v[0] != 0 ? 1 : 0) | (m.v[1] != 0 ? 2 : 0); }
SHADELAB_LANE std::array<int, 2> truncate(Lane2 a) {
    return {static_cast<int>(a.v[0]), static_cast<int>(a.v[1])};
}
#endif
SHADELAB_LANE double get(Lane2 a, int k) { return a.v[k]; }

// ---- Four lanes (AVX2) -------------------------------------------------------------------

#if defined(__AVX2__)
struct Mask4 {
    __m256d v;
};
struct Lane4 {
    static constexpr int kWidth = 4;
    static constexpr int kAll = 15;
    __m256d v;
    Lane4() = default;
    Lane4(double x) : v(_mm256_set1_pd(x)) {}  // NOLINT(google-explicit-constructor): every lane
    explicit Lane4(__m256d x) : v(x) {}
    [[gnu::always_inline]] static Lane4 iota(int i) {
        return Lane4(_mm256_set_pd(static_cast<double>(i + 3), static_cast<double>(i + 2),
                                   static_cast<double>(i + 1), static_cast<double>(i)));
    }
    [[gnu::always_inline]] static Lane4 load_depth(const double* p, int count) {
        if (count >= 4) return Lane4(_mm256_loadu_pd(p));
        const double beyond = -std::numeric_limits<double>::infinity();  // never nearer
        return Lane4(_mm256_set_pd(count > 3 ? p[3] : beyond, count > 2 ? p[2] : beyond,
                                   count > 1 ? p[1] : beyond, p[0]));
    }
    [[gnu::always_inline]] static Lane4 load(const double* p) { return Lane4(_mm256_loadu_pd(p)); }
    [[gnu::always_inline]] void store(double* p) const { _mm256_storeu_pd(p, v); }
};
SHADELAB_LANE Lane4 operator+(Lane4 a, Lane4 b) { return Lane4(_mm256_add_pd(a.v, b.v)); }
SHADELAB_LANE Lane4 operator-(Lane4 a, Lane4 b) { return Lane4(_mm256_sub_pd(a.v, b.v)); }
SHADELAB_LANE Lane4 operator*(Lane4 a, Lane4 b) { return Lane4(_mm256_mul_pd(a.v, b.v)); }
SHADELAB_LANE Lane4 operator/(Lane4 a, Lane4 b) { return Lane4(_mm256_div_pd(a.v, b.v)); }
SHADELAB_LANE Lane4 operator-(Lane4 a) { return Lane4(_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))); }
SHADELAB_LANE Lane4 sqrt(Lane4 a) { return Lane4(_mm256_sqrt_pd(a.v)); }
SHADELAB_LANE Mask4 less(Lane4 a, Lane4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
SHADELAB_LANE Mask4 equal(Lane4 a, Lane4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_EQ_OQ)}; }
SHADELAB_LANE Mask4 greater_equal(Lane4 a, Lane4 b) {
    return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)};
}
SHADELAB_LANE Mask4 mask_and(Mask4 a, Mask4 b) { return {_mm256_and_pd(a.v, b.v)}; }
SHADELAB_LANE Lane4 select(Mask4 m, Lane4 a, Lane4 b) {
    return Lane4(_mm256_blendv_pd(b.v, a.v, m.v));
}
SHADELAB_LANE int bits(Mask4 m) { return _mm256_movemask_pd(m.v); }
SHADELAB_LANE double get(Lane4 a, int k) {
    alignas(32) double lanes[4];
    _mm256_store_pd(lanes, a.v);
    return lanes[k];
}
SHADELAB_LANE std::array<int, 4> truncate(Lane4 a) {
    alignas(16) std::array<int, 4> out;
    _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), _mm256_cvttpd_epi32(a.v));
    return out;
}

// ---- Eight lanes (two AVX2 registers) ----------------------------------------------------

/// Two four-lane values side by side, every operation on both: the same per-lane operations as
/// Lane4, but two independent chains of dependent instructions in one loop body, so the long
/// latencies of the model (square roots, divisions, the shininess power) of one half overlap
/// those of the other. For the model and the Phong queue's flush only: no iota / load_depth
/// (the span loops run on Lane4).
struct Mask8 {
    __m256d lo, hi;
};
struct Lane8 {
    static constexpr int kWidth = 8;
    static constexpr int kAll = 255;
    __m256d lo, hi;
    Lane8() = default;
    Lane8(double x) : lo(_mm256_set1_pd(x)), hi(lo) {}  // NOLINT(google-explicit-constructor)
    Lane8(__m256d l, __m256d h) : lo(l), hi(h) {}
    [[gnu::always_inline]] static Lane8 load(const double* p) {
        return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)};
    }
    [[gnu::always_inline]] void store(double* p) const {
        _mm256_storeu_pd(p, lo);
        _mm256_storeu_pd(p + 4, hi);
    }
};
SHADELAB_LANE Lane8 operator+(Lane8 a, Lane8 b) {
    return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)};
}
SHADELAB_LANE Lane8 operator-(Lane8 a, Lane8 b) {
    return {_mm256_sub_pd(a.lo, b.lo), _mm256_sub_pd(a.hi, b.hi)};
}
SHADELAB_LANE Lane8 operator*(Lane8 a, Lane8 b) {
    return {_mm256_mul_pd(a.lo, b.lo), _mm256_mul_pd(a.hi, b.hi)};
}
SHADELAB_LANE Lane8 operator/(Lane8 a, Lane8 b) {
    return {_mm256_div_pd(a.lo, b.lo), _mm256_div_pd(a.hi, b.hi)};
}
SHADELAB_LANE Lane8 operator-(Lane8 a) {
    const __m256d sign = _mm256_set1_pd(-0.0);
    return {_mm256_xor_pd(a.lo, sign), _mm256_xor_pd(a.hi, sign)};
}
SHADELAB_LANE Lane8 sqrt(Lane8 a) { return {_mm256_sqrt_pd(a.lo), _mm256_sqrt_pd(a.hi)}; }
SHADELAB_LANE Mask8 less(Lane8 a, Lane8 b) {
    return {_mm256_cmp_pd(a.lo, b.lo, _CMP_LT_OQ), _mm256_cmp_pd(a.hi, b.hi, _CMP_LT_OQ)};
}
SHADELAB_LANE Mask8 equal(Lane8 a, Lane8 b) {
    return {_mm256_cmp_pd(a.lo, b.lo, _CMP_EQ_OQ), _mm256_cmp_pd(a.hi, b.hi, _CMP_EQ_OQ)};
}
SHADELAB_LANE Mask8 greater_equal(Lane8 a, Lane8 b) {
    return {_mm256_cmp_pd(a.lo, b.lo, _CMP_GE_OQ), _mm256_cmp_pd(a.hi, b.hi, _CMP_GE_OQ)};
}
SHADELAB_LANE Mask8 mask_and(Mask8 a, Mask8 b) {
    return {_mm256_and_pd(a.lo, b.lo), _mm256_and_pd(a.hi, b.hi)};
}
SHADELAB_LANE Lane8 select(Mask8 m, Lane8 a, Lane8 b) {
    return {_mm256_blendv_pd(b.lo, a.lo, m.lo), _mm256_blendv_pd(b.hi, a.hi, m.hi)};
}
SHADELAB_LANE int bits(Mask8 m) {
    return _mm256_movemask_pd(m.lo) | (_mm256_movemask_pd(m.hi) << 4);
}
SHADELAB_LANE double get(Lane8 a, int k) {
    alignas(32) double lanes[8];
    _mm256_store_pd(lanes, a.lo);
    _mm256_store_pd(lanes + 4, a.hi);
    return lanes[k];
}
SHADELAB_LANE std::array<int, 8> truncate(Lane8 a) {
    alignas(32) std::array<int, 8> out;
    _mm256_store_si256(reinterpret_cast<__m256i*>(out.data()),
                       _mm256_set_m128i(_mm256_cvttpd_epi32(a.hi), _mm256_cvttpd_epi32(a.lo)));
    return out;
}

// ---- Sixteen lanes (two Lane8) -----------------------------------------------------------

/// Two Lane8 side by side: four independent chains of the model's dependent operations in one
/// loop body, for the Phong queue's flush only.
struct Mask16 {
    Mask8 lo, hi;
};
struct Lane16 {
    static constexpr int kWidth = 16;
    static constexpr int kAll = 0xffff;
    Lane8 lo, hi;
    Lane16() = default;
    Lane16(double x) : lo(x), hi(x) {}  // NOLINT(google-explicit-constructor): every lane
    Lane16(Lane8 l, Lane8 h) : lo(l), hi(h) {}
    [[gnu::always_inline]] static Lane16 load(const double* p) {
        return {Lane8::load(p), Lane8::load(p + 8)};
    }
    [[gnu::always_inline]] void store(double* p) const {
        lo.store(p);
        hi.store(p + 8);
    }
};
SHADELAB_LANE Lane16 operator+(Lane16 a, Lane16 b) { return {a.lo + b.lo, a.hi + b.hi}; }
SHADELAB_LANE Lane16 operator-(Lane16 a, Lane16 b) { return {a.lo - b.lo, a.hi - b.hi}; }
SHADELAB_LANE Lane16 operator*(Lane16 a, Lane16 b) { return {a.lo * b.lo, a.hi * b.hi}; }
SHADELAB_LANE Lane16 operator/(Lane16 a, Lane16 b) { return {a.lo / b.lo, a.hi / b.hi}; }
SHADELAB_LANE Lane16 operator-(Lane16 a) { return {-a.lo, -a.hi}; }
SHADELAB_LANE Lane16 sqrt(Lane16 a) { return {sqrt(a.lo), sqrt(a.hi)}; }
SHADELAB_LANE Mask16 less(Lane16 a, Lane16 b) { return {less(a.lo, b.lo), less(a.hi, b.hi)}; }
SHADELAB_LANE Mask16 equal(Lane16 a, Lane16 b) { return {equal(a.lo, b.lo), equal(a.hi, b.hi)}; }
SHADELAB_LANE Mask16 greater_equal(Lane16 a, Lane16 b) {
    return {greater_equal(a.lo, b.lo), greater_equal(a.hi, b.hi)};
}
SHADELAB_LANE Mask16 mask_and(Mask16 a, Mask16 b) {
    return {mask_and(a.lo, b.lo), mask_and(a.hi, b.hi)};
}
SHADELAB_LANE Lane16 select(Mask16 m, Lane16 a, Lane16 b) {
    return {select(m.lo, a.lo, b.lo), select(m.hi, a.hi, b.hi)};
}
SHADELAB_LANE int bits(Mask16 m) { return bits(m.lo) | (bits(m.hi) << 8); }
SHADELAB_LANE double get(Lane16 a, int k) { return k < 8 ? get(a.lo, k) : get(a.hi, k - 8); }
SHADELAB_LANE std::array<int, 16> truncate(Lane16 a) {
    const std::array<int, 8> l = truncate(a.lo), h = truncate(a.hi);
    std::array<int, 16> out;
    for (int k = 0; k < 8; ++k) out[static_cast<std::size_t>(k)] = l[static_cast<std::size_t>(k)];
    for (int k = 0; k < 8; ++k) out[static_cast<std::size_t>(k + 8)] = h[static_cast<std::size_t>(k)];
    return out;
}
#endif

}  // namespace shadelab::core

#undef SHADELAB_LANE
