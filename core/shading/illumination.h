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
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace shadelab::core {

/// x^k by binary exponentiation: the shininess power of the specular term for integer n (several
/// times faster than std::pow and as deterministic). The product of the squares x^(2^i) of k's
/// set bits, lowest first: ((x^(2^i0) · x^(2^i1)) · x^(2^i2)) ...; the lowest square stands for
/// 1 · x^(2^i0) (exactly it), and no square is taken past the highest bit.
template <class L>
L integer_power(L x, unsigned k) noexcept {
    if (k == 0) return 1.0;
    L base = x;
    for (; (k & 1u) == 0; k >>= 1) base = base * base;
    L result = base;
    for (k >>= 1; k != 0; k >>= 1) {
        base = base * base;
        if (k & 1u) result = result * base;
    }
    return result;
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

/// Three coordinates (x, y, z) over a lane type L (lanes.h): lane k of each is point k's.
template <class L>
struct LaneVec3 {
    L c[3];
    L& operator[](int j) noexcept { return c[j]; }
    const L& operator[](int j) const noexcept { return c[j]; }
};

/// glm::dot per lane: (a.x·b.x + a.y·b.y) + a.z·b.z, GLM's order.
template <class L>
L dot(const LaneVec3<L>& a, const LaneVec3<L>& b) noexcept {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// The model above for one material, written once over a lane type (lanes.h: one, two or four
/// points at a time), with the constants of the material and the lights computed once (Ia·Ka,
/// which lights are directional, whether n is a small integer). Every branch of the one-point
/// model is a per-lane select, so lane k of a result is, bit for bit, the model at point k:
/// illuminate() is this kernel on one lane, and the renderer's two- and four-lane loops give the
/// same bytes (tests compare the widths on random points, normals, lights and materials).
class IlluminationKernel {
public:
    IlluminationKernel(const Lighting& lighting, const Material& material);

    /// I at world point `p` with unit normal `n` (one lane).
    glm::dvec3 operator()(const glm::dvec3& p, const glm::dvec3& n) const noexcept;

    /// I at the points p (lane k: point k) with unit normals n (a zero n: ambient only).
    template <class L>
    [[gnu::always_inline]] LaneVec3<L> shade(const LaneVec3<L>& p,
                                            const LaneVec3<L>& n) const noexcept {
        const L zero = 0.0;
        // Ia·Ka: the ambient (scattered) light.
        LaneVec3<L> intensity{L(ambient_.x), L(ambient_.y), L(ambient_.z)};
        if (lights_.empty()) return intensity;
        // V: to the eye (perspective; zero at the eye itself) or the view direction (parallel).
        LaneVec3<L> v{L(view_to_eye_.x), L(view_to_eye_.y), L(view_to_eye_.z)};
        L eye_len2 = zero;
        if (perspective_) {
            const LaneVec3<L> d{eye_.x - p[0], eye_.y - p[1], eye_.z - p[2]};
            eye_len2 = dot(d, d);
            const L inv = 1.0 / sqrt(eye_len2);
            const auto positive = less(zero, eye_len2);
            for (int j = 0; j < 3; ++j) v[j] = d[j] * inv;
            if (bits(positive) != L::kAll)  // the eye at a point: rare, so the select is skipped
                for (int j = 0; j < 3; ++j) v[j] = select(positive, v[j], zero);
        }
        // 1 / (d + K), d the distance of attenuation_distance().
        L point_factor = 1.0;
        if (attenuation_) {
            L d;
            if (perspective_) {
                d = sqrt(eye_len2);  // |eye − P|
            } else {
                const LaneVec3<L> pe{p[0] - eye_.x, p[1] - eye_.y, p[2] - eye_.z};
                const LaneVec3<L> ve{L(view_to_eye_.x), L(view_to_eye_.y), L(view_to_eye_.z)};
                const L depth = -dot(pe, ve) - min_depth_;
                d = select(less(zero, depth), depth, zero);  // std::max(0.0, depth)
            }
            point_factor = 1.0 / (d + k_);
        }
        for (const KernelLight& light : lights_) {
            // L: to a point light (zero at the light itself), or the directional light's.
            LaneVec3<L> l{L(light.l.x), L(light.l.y), L(light.l.z)};
            if (light.point) {
                const LaneVec3<L> d{light.position.x - p[0], light.position.y - p[1],
                                    light.position.z - p[2]};
                const L len2 = dot(d, d);
                const L inv = 1.0 / sqrt(len2);
                const auto positive = less(zero, len2);
                for (int j = 0; j < 3; ++j) l[j] = d[j] * inv;
                if (bits(positive) != L::kAll)
                    for (int j = 0; j < 3; ++j) l[j] = select(positive, l[j], zero);
            }
            // Light behind the surface (N·L <= 0): no diffuse, no specular.
            const L n_dot_l = dot(n, l);
            const auto lit = less(zero, n_dot_l);
            const int lit_bits = bits(lit);
            if (lit_bits == 0) continue;
            // R = 2(N·L)N − L; the specular term W(θ)·max(0, R·V)^n.
            const L twice = 2.0 * n_dot_l;
            const LaneVec3<L> r{twice * n[0] - l[0], twice * n[1] - l[1], twice * n[2] - l[2]};
            const L r_dot_v = dot(r, v);
            L w = ks_;
            if (!constant_w_) {
                // θ = angle(L, N) in degrees, only for a W curve (acos is skipped for a constant Ks).
                double lanes[L::kWidth];
                for (int k = 0; k < L::kWidth; ++k)
                    lanes[k] = specular_w(*material_, std::acos(std::min(1.0, get(n_dot_l, k))) *
                                                          (180.0 / std::numbers::pi));
                w = L::load(lanes);
            }
            // max(0, R·V)^0 = 1: with n = 0 the term is W even where R·V <= 0.
            const L term_specular =
                select(less(zero, r_dot_v), w * power(r_dot_v), shininess_ == 0.0 ? w : zero);
            // Ip / (d + K) for attenuated point lights, else Ip; then Ip·(Kd·N·L + specular).
            const bool attenuated = light.point && attenuation_;
            for (int j = 0; j < 3; ++j) {
                const L ip = attenuated ? point_factor * light.intensity[j] : L(light.intensity[j]);
                const L sum = intensity[j] + ip * (kd_[j] * n_dot_l + term_specular);
                intensity[j] = lit_bits == L::kAll ? sum : select(lit, sum, intensity[j]);
            }
        }
        return intensity;
    }

private:
    struct KernelLight {
        bool point;
        glm::dvec3 position, l, intensity;
    };
    /// x^n: integer_power for integer n in [0, 4096], else std::pow per lane.
    template <class L>
    [[gnu::always_inline]] L power(L x) const noexcept {
        if (integer_power_ >= 0) return integer_power(x, static_cast<unsigned>(integer_power_));
        double lanes[L::kWidth];
        for (int k = 0; k < L::kWidth; ++k) lanes[k] = std::pow(get(x, k), shininess_);
        return L::load(lanes);
    }

    glm::dvec3 ambient_, eye_, view_to_eye_, kd_;
    bool perspective_, attenuation_, constant_w_;
    double k_, min_depth_, ks_, shininess_;
    int integer_power_;  ///< n when an integer in [0, 4096], else −1
    const Material* material_;
    std::vector<KernelLight> lights_;
};

}  // namespace shadelab::core
