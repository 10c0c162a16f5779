#pragma once
/// \file
/// The lecture's illumination model ("Суммарная модель освещения"), per colour channel, at a
/// surface point P with unit normal N, unit vector L to the light, V to the viewer and the
/// mirror direction R = 2(N·L)N − L:
///
///     I = Ia·Ka + Σ_lights Ip / (d + K) · (Kd·max(0, N·L) + W(θ)·max(0, R·V)^n)
///
/// Ia is the ambient (scattered) light, Ka its reflection coefficient, Ip a light's intensity,
/// Kd the diffuse (Lambert) coefficient, n the shininess (Phong's cos^n of the angle between R
/// and V), and W(θ) the specular reflection curve of the angle of incidence θ = angle(L, N) in
/// degrees: a constant Ks, or a piecewise-linear curve (mirror-like, shiny, dull materials of the
/// lecture). The specular term is 0 where N·L <= 0 (the light is behind the surface). The
/// attenuation 1 / (d + K) applies to point lights only; d is the distance from the centre of
/// projection (perspective) or from the object nearest to the viewer (parallel).
/// Reference: Foley et al., 16.1-16.2; Phong, "Illumination for computer generated pictures", 1975.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
/// The four-lane kernel (AVX2, compiled per function and chosen at run time by the renderer).
#define SHADELAB_HAVE_AVX2_KERNEL 1
#include <immintrin.h>
#endif

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace shadelab::core {

/// x^k by binary exponentiation: the shininess power of the specular term for integer n (several
/// times faster than std::pow and as deterministic). illuminate() and IlluminationKernel both use
/// it, so their results stay bit-identical.
inline double integer_power(double x, unsigned k) noexcept {
    double result = 1.0;
    double base = x;
    while (k != 0) {
        if (k & 1u) result *= base;
        base *= base;
        k >>= 1;
    }
    return result;
}

/// Two doubles as one value (a GCC/Clang vector: one SSE2 register on x86-64, the baseline). Each
/// lane's +, −, ×, ÷ and square root is the IEEE operation on that lane alone, so a lane computes
/// bit for bit what scalar code with the same operations in the same order computes (the code is
/// compiled without floating-point contraction).
using Double2 = double __attribute__((vector_size(16)));
/// Three coordinates (x, y, z) of two points, one point per lane.
struct Vec3x2 {
    Double2 c[3];
    Double2& operator[](int j) noexcept { return c[j]; }
    const Double2& operator[](int j) const noexcept { return c[j]; }
};

inline Double2 splat2(double v) noexcept { return Double2{v, v}; }
#if defined(__SSE2__)
/// Per-lane truth of a comparison: all bits of the lane set, or none (SSE2's compare masks).
using Mask2 = Double2;
inline Mask2 less2(Double2 a, Double2 b) noexcept { return _mm_cmplt_pd(a, b); }
inline Mask2 equal2(Double2 a, Double2 b) noexcept { return _mm_cmpeq_pd(a, b); }
inline Mask2 and2(Mask2 a, Mask2 b) noexcept { return _mm_and_pd(a, b); }
/// Lane k of a where m is set, else lane k of b.
inline Double2 select2(Mask2 m, Double2 a, Double2 b) noexcept {
    return _mm_or_pd(_mm_and_pd(m, a), _mm_andnot_pd(m, b));
}
/// Bit k set when lane k of m is.
inline int bits2(Mask2 m) noexcept { return _mm_movemask_pd(m); }
#else
using Mask2 = std::int64_t __attribute__((vector_size(16)));
inline Mask2 less2(Double2 a, Double2 b) noexcept { return std::bit_cast<Mask2>(a < b); }
inline Mask2 equal2(Double2 a, Double2 b) noexcept { return std::bit_cast<Mask2>(a == b); }
inline Mask2 and2(Mask2 a, Mask2 b) noexcept { return a & b; }
inline Double2 select2(Mask2 m, Double2 a, Double2 b) noexcept {
    return std::bit_cast<Double2>((std::bit_cast<Mask2>(a) & m) | (std::bit_cast<Mask2>(b) & ~m));
}
inline int bits2(Mask2 m) noexcept { return (m[0] != 0 ? 1 : 0) | (m[1] != 0 ? 2 : 0); }
#endif
/// std::sqrt per lane.
inline Double2 sqrt2(Double2 x) noexcept {
#if defined(__SSE2__)
    return _mm_sqrt_pd(x);
#else
    return Double2{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}
/// glm::dot per lane: (a.x·b.x + a.y·b.y) + a.z·b.z, GLM's order.
inline Double2 dot2(const Vec3x2& a, const Vec3x2& b) noexcept {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// Surface reflection coefficients, each channel in 0..1 (W may be any non-negative value).
struct Material {
    glm::dvec3 ka{1.0};  ///< ambient
    glm::dvec3 kd{0.8};  ///< diffuse
    double ks = 0.2;     ///< constant W(θ), used when w_curve is empty
    /// W(θ): points (θ in degrees, w) with strictly increasing θ, joined linearly, constant beyond
    /// the end points. Empty: W = ks.
    std::vector<glm::dvec2> w_curve;
    double shininess = 16.0;  ///< n, >= 0
};

/// W(θ) of `material` at incidence angle `theta_deg`.
double specular_w(const Material& material, double theta_deg) noexcept;

enum class LightType { kPoint, kDirectional };

/// A light source. Point lights radiate from `position`; directional lights (at infinity) send
/// light along `direction` (the way it travels; need not be normalized, must not be zero).
struct Light {
    LightType type = LightType::kPoint;
    glm::dvec3 position{0.0};
    glm::dvec3 direction{0.0, 0.0, -1.0};
    glm::dvec3 intensity{1.0};  ///< Ip per channel, >= 0
};

/// Everything the model needs besides the surface: lights, viewer and attenuation, in world
/// space. Build it with make_lighting() so the derived fields are consistent.
struct Lighting {
    glm::dvec3 ambient{0.0};  ///< Ia
    std::vector<Light> lights;
    bool perspective = true;      ///< V = normalize(eye - P), else V = view_to_eye
    glm::dvec3 eye{0.0};
    glm::dvec3 view_to_eye{0.0, 0.0, 1.0};  ///< normalize(eye - target): V of a parallel view
    bool attenuation = false;
    double k = 1.0;            ///< K, > 0
    double min_depth = 0.0;    ///< parallel: min over the scene's vertices of depth(X)
    /// Derived for the lights: L of each directional light (−normalize(direction)).
    std::vector<glm::dvec3> directional_l;
};

/// Fills the derived fields (directional L vectors). Call after setting lights.
void finish_lighting(Lighting& lighting);

/// The attenuation distance d at P: perspective |eye − P|; parallel depth(P) − min_depth with
/// depth(X) = (X − eye) · normalize(target − eye) (clamped at 0).
double attenuation_distance(const Lighting& lighting, const glm::dvec3& p) noexcept;

/// I at world point `p` with unit normal `n` (a zero `n` gives the ambient term only).
glm::dvec3 illuminate(const Lighting& lighting, const Material& material, const glm::dvec3& p,
                      const glm::dvec3& n) noexcept;

/// illuminate() for one material, with the constants of the material and the lights computed
/// once (Ia·Ka, which lights are directional, whether n is a small integer) and the whole model
/// inlined into the caller's pixel loop. It performs the same floating-point operations in the
/// same order as illuminate(), so its results are bit-identical (render_core_test compares the
/// two on random points, normals, lights and materials): it is only faster.
class IlluminationKernel {
public:
    IlluminationKernel(const Lighting& lighting, const Material& material);

    /// illuminate(lighting, material, p, n), bit for bit.
    glm::dvec3 operator()(const glm::dvec3& p, const glm::dvec3& n) const noexcept {
        glm::dvec3 intensity = ambient_;
        if (lights_.empty()) return intensity;
        glm::dvec3 v = view_to_eye_;
        double eye_len2 = 0.0;
        if (perspective_) {
            const glm::dvec3 d = eye_ - p;
            eye_len2 = glm::dot(d, d);
            v = eye_len2 > 0.0 ? d * (1.0 / std::sqrt(eye_len2)) : glm::dvec3(0.0);
        }
        double point_factor = 1.0;
        if (attenuation_) {
            // attenuation_distance(): |eye − P| is sqrt of the same dot product.
            const double d = perspective_
                                 ? std::sqrt(eye_len2)
                                 : std::max(0.0, -glm::dot(p - eye_, view_to_eye_) - min_depth_);
            point_factor = 1.0 / (d + k_);
        }
        for (const KernelLight& light : lights_) {
            glm::dvec3 l = light.l;
            if (light.point) {
                const glm::dvec3 d = light.position - p;
                const double len2 = glm::dot(d, d);
                l = len2 > 0.0 ? d * (1.0 / std::sqrt(len2)) : glm::dvec3(0.0);
            }
            const double n_dot_l = glm::dot(n, l);
            if (!(n_dot_l > 0.0)) continue;
            double term_specular = 0.0;
            const glm::dvec3 r = 2.0 * n_dot_l * n - l;
            const double r_dot_v = glm::dot(r, v);
            const double w = constant_w_ ? ks_
                                         : specular_w(*material_, std::acos(std::min(1.0, n_dot_l)) *
                                                                      (180.0 / std::numbers::pi));
            if (r_dot_v > 0.0) {
                term_specular = w * power(r_dot_v);
            } else if (shininess_ == 0.0) {
                term_specular = w;
            }
            // factor · Ip: a constant for directional lights and without attenuation (1 · Ip).
            const glm::dvec3 ip =
                light.point && attenuation_ ? point_factor * light.intensity : light.intensity;
            intensity += ip * (kd_ * n_dot_l + term_specular);
        }
        return intensity;
    }

    /// operator() on two points at once: lane k of the result is operator()(p_k, n_k), bit for
    /// bit (the same operations in the same order on each lane; a branch of the scalar code
    /// becomes a per-lane select). The renderer's Phong span loop shades pixel pairs with it.
    [[gnu::always_inline]] Vec3x2 operator()(const Vec3x2& p, const Vec3x2& n) const noexcept {
        const Double2 zero = splat2(0.0);
        Vec3x2 intensity{splat2(ambient_.x), splat2(ambient_.y), splat2(ambient_.z)};
        if (lights_.empty()) return intensity;
        Vec3x2 v{splat2(view_to_eye_.x), splat2(view_to_eye_.y), splat2(view_to_eye_.z)};
        Double2 eye_len2 = zero;
        if (perspective_) {
            const Vec3x2 d{eye_.x - p[0], eye_.y - p[1], eye_.z - p[2]};
            eye_len2 = dot2(d, d);
            const Double2 inv = 1.0 / sqrt2(eye_len2);
            const Mask2 positive = less2(zero, eye_len2);
            for (int j = 0; j < 3; ++j) v[j] = d[j] * inv;
            if (bits2(positive) != 3)  // the eye at a point: rare, so the select is skipped
                for (int j = 0; j < 3; ++j) v[j] = select2(positive, v[j], zero);
        }
        Double2 point_factor = splat2(1.0);
        if (attenuation_) {
            Double2 d;
            if (perspective_) {
                d = sqrt2(eye_len2);
            } else {
                const Vec3x2 pe{p[0] - eye_.x, p[1] - eye_.y, p[2] - eye_.z};
                const Vec3x2 ve{splat2(view_to_eye_.x), splat2(view_to_eye_.y),
                                splat2(view_to_eye_.z)};
                const Double2 depth = -dot2(pe, ve) - min_depth_;
                d = select2(less2(zero, depth), depth, zero);  // std::max(0.0, depth)
            }
            point_factor = 1.0 / (d + k_);
        }
        for (const KernelLight& light : lights_) {
            Vec3x2 l{splat2(light.l.x), splat2(light.l.y), splat2(light.l.z)};
            if (light.point) {
                const Vec3x2 d{light.position.x - p[0], light.position.y - p[1],
                               light.position.z - p[2]};
                const Double2 len2 = dot2(d, d);
                const Double2 inv = 1.0 / sqrt2(len2);
                const Mask2 positive = less2(zero, len2);
                for (int j = 0; j < 3; ++j) l[j] = d[j] * inv;
                if (bits2(positive) != 3)
                    for (int j = 0; j < 3; ++j) l[j] = select2(positive, l[j], zero);
            }
            const Double2 n_dot_l = dot2(n, l);
            const Mask2 lit = less2(zero, n_dot_l);
            const int lit_bits = bits2(lit);
            if (lit_bits == 0) continue;
            const Double2 twice = 2.0 * n_dot_l;
            const Vec3x2 r{twice * n[0] - l[0], twice * n[1] - l[1], twice * n[2] - l[2]};
            const Double2 r_dot_v = dot2(r, v);
            Double2 w = splat2(ks_);
            if (!constant_w_) {
                for (int k = 0; k < 2; ++k)
                    w[k] = specular_w(*material_, std::acos(std::min(1.0, n_dot_l[k])) *
                                                      (180.0 / std::numbers::pi));
            }
            const Double2 term_specular = select2(less2(zero, r_dot_v), w * power(r_dot_v),
                                                  shininess_ == 0.0 ? w : zero);
            const bool attenuated = light.point && attenuation_;
            for (int j = 0; j < 3; ++j) {
                const Double2 ip =
                    attenuated ? point_factor * light.intensity[j] : splat2(light.intensity[j]);
                const Double2 sum = intensity[j] + ip * (kd_[j] * n_dot_l + term_specular);
                intensity[j] = lit_bits == 3 ? sum : select2(lit, sum, intensity[j]);
            }
        }
        return intensity;
    }

#if defined(SHADELAB_HAVE_AVX2_KERNEL)
    /// operator() on four points at once, lane k of p[j] / n[j] / out[j] being coordinate j of
    /// point k; bit for bit operator()'s on each lane, like the two-lane form. Only for CPUs with
    /// AVX2 (`__builtin_cpu_supports("avx2")`); no FMA, so no operation is fused.
    __attribute__((target("avx2"), always_inline)) inline void shade4(
        const __m256d* p, const __m256d* n, __m256d* out) const noexcept {
        const __m256d zero = _mm256_setzero_pd();
        for (int j = 0; j < 3; ++j) out[j] = _mm256_set1_pd(ambient_[j]);
        if (lights_.empty()) return;
        __m256d v[3];
        for (int j = 0; j < 3; ++j) v[j] = _mm256_set1_pd(view_to_eye_[j]);
        __m256d eye_len2 = zero;
        if (perspective_) {
            __m256d d[3];
            for (int j = 0; j < 3; ++j) d[j] = _mm256_set1_pd(eye_[j]) - p[j];
            eye_len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            const __m256d inv = 1.0 / _mm256_sqrt_pd(eye_len2);
            const __m256d positive = _mm256_cmp_pd(zero, eye_len2, _CMP_LT_OQ);
            for (int j = 0; j < 3; ++j) v[j] = d[j] * inv;
            if (_mm256_movemask_pd(positive) != 15)
                for (int j = 0; j < 3; ++j) v[j] = select4(positive, v[j], zero);
        }
        __m256d point_factor = _mm256_set1_pd(1.0);
        if (attenuation_) {
            __m256d d;
            if (perspective_) {
                d = _mm256_sqrt_pd(eye_len2);
            } else {
                __m256d pe[3];
                for (int j = 0; j < 3; ++j) pe[j] = p[j] - _mm256_set1_pd(eye_[j]);
                const __m256d dot = pe[0] * _mm256_set1_pd(view_to_eye_.x) +
                                    pe[1] * _mm256_set1_pd(view_to_eye_.y) +
                                    pe[2] * _mm256_set1_pd(view_to_eye_.z);
                const __m256d depth = -dot - _mm256_set1_pd(min_depth_);
                d = select4(_mm256_cmp_pd(zero, depth, _CMP_LT_OQ), depth, zero);
            }
            point_factor = 1.0 / (d + _mm256_set1_pd(k_));
        }
        for (const KernelLight& light : lights_) {
            __m256d l[3];
            for (int j = 0; j < 3; ++j) l[j] = _mm256_set1_pd(light.l[j]);
            if (light.point) {
                __m256d d[3];
                for (int j = 0; j < 3; ++j) d[j] = _mm256_set1_pd(light.position[j]) - p[j];
                const __m256d len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                const __m256d inv = 1.0 / _mm256_sqrt_pd(len2);
                const __m256d positive = _mm256_cmp_pd(zero, len2, _CMP_LT_OQ);
                for (int j = 0; j < 3; ++j) l[j] = d[j] * inv;
                if (_mm256_movemask_pd(positive) != 15)
                    for (int j = 0; j < 3; ++j) l[j] = select4(positive, l[j], zero);
            }
            const __m256d n_dot_l = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
            const __m256d lit = _mm256_cmp_pd(zero, n_dot_l, _CMP_LT_OQ);
            const int lit_bits = _mm256_movemask_pd(lit);
            if (lit_bits == 0) continue;
            const __m256d twice = 2.0 * n_dot_l;
            __m256d r[3];
            for (int j = 0; j < 3; ++j) r[j] = twice * n[j] - l[j];
            const __m256d r_dot_v = r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
            __m256d w = _mm256_set1_pd(ks_);
            if (!constant_w_) {
                alignas(32) double lanes[4];
                _mm256_store_pd(lanes, n_dot_l);
                for (double& x : lanes)
                    x = specular_w(*material_, std::acos(std::min(1.0, x)) * (180.0 / std::numbers::pi));
                w = _mm256_load_pd(lanes);
            }
            __m256d powered;
            if (integer_power_ < 0) {
                alignas(32) double lanes[4];
                _mm256_store_pd(lanes, r_dot_v);
                for (double& x : lanes) x = std::pow(x, shininess_);
                powered = _mm256_load_pd(lanes);
            } else {
                __m256d result = _mm256_set1_pd(1.0);
                __m256d base = r_dot_v;
                for (auto k = static_cast<unsigned>(integer_power_); k != 0; k >>= 1) {
                    if (k & 1u) result = result * base;
                    base = base * base;
                }
                powered = result;
            }
            const __m256d term_specular = select4(_mm256_cmp_pd(zero, r_dot_v, _CMP_LT_OQ), w * powered,
                                                 shininess_ == 0.0 ? w : zero);
            const bool attenuated = light.point && attenuation_;
            for (int j = 0; j < 3; ++j) {
                const __m256d ip = attenuated ? point_factor * light.intensity[j]
                                              : _mm256_set1_pd(light.intensity[j]);
                const __m256d sum = out[j] + ip * (kd_[j] * n_dot_l + term_specular);
                out[j] = lit_bits == 15 ? sum : select4(lit, sum, out[j]);
            }
        }
    }
    /// Lane k of a where m is set, else lane k of b.
    __attribute__((target("avx2"), always_inline)) static inline __m256d select4(
        __m256d m, __m256d a, __m256d b) noexcept {
        return _mm256_blendv_pd(b, a, m);
    }
#endif

private:
    struct KernelLight {
        bool point;
        glm::dvec3 position, l, intensity;
    };
    /// illumination.cpp's power(): integer_power, or std::pow for non-integer n.
    double power(double x) const noexcept {
        if (integer_power_ < 0) return std::pow(x, shininess_);
        return integer_power(x, static_cast<unsigned>(integer_power_));
    }
    /// power() per lane.
    Double2 power(Double2 x) const noexcept {
        if (integer_power_ < 0) return Double2{std::pow(x[0], shininess_), std::pow(x[1], shininess_)};
        Double2 result = splat2(1.0);
        Double2 base = x;
        for (auto k = static_cast<unsigned>(integer_power_); k != 0; k >>= 1) {
            if (k & 1u) result *= base;
            base *= base;
        }
        return result;
    }

    glm::dvec3 ambient_, eye_, view_to_eye_, kd_;
    bool perspective_, attenuation_, constant_w_;
    double k_, min_depth_, ks_, shininess_;
    int integer_power_;  ///< n when an integer in [0, 4096], else −1
    const Material* material_;
    std::vector<KernelLight> lights_;
};

}  // namespace shadelab::core
