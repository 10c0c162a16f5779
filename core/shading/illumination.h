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

#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace shadelab::core {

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

}  // namespace shadelab::core
