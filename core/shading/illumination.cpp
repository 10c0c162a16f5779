#include "core/shading/illumination.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace shadelab::core {

double specular_w(const Material& material, double theta_deg) noexcept {
    const auto& c = material.w_curve;
    if (c.empty()) return material.ks;
    if (theta_deg <= c.front().x) return c.front().y;
    if (theta_deg >= c.back().x) return c.back().y;
    // First point with θ greater than theta_deg; the segment ends there.
    const auto it = std::upper_bound(c.begin(), c.end(), theta_deg,
                                     [](double t, const glm::dvec2& p) { return t < p.x; });
    const glm::dvec2& b = *it;
    const glm::dvec2& a = *(it - 1);
    const double s = (theta_deg - a.x) / (b.x - a.x);
    return a.y + s * (b.y - a.y);
}

void finish_lighting(Lighting& lighting) {
    lighting.directional_l.clear();
    for (const Light& light : lighting.lights) {
        lighting.directional_l.push_back(light.type == LightType::kDirectional
                                             ? -glm::normalize(light.direction)
                                             : glm::dvec3(0.0));
    }
}

double attenuation_distance(const Lighting& lighting, const glm::dvec3& p) noexcept {
    if (lighting.perspective) return glm::length(lighting.eye - p);
    // depth(P) = (P − eye) · normalize(target − eye) = −(P − eye) · view_to_eye.
    const double depth = -glm::dot(p - lighting.eye, lighting.view_to_eye);
    return std::max(0.0, depth - lighting.min_depth);
}

namespace {

/// x^n for x in (0, 1]: binary exponentiation for integer n up to 4096 (the common shininess
/// values; several times faster than std::pow, and as deterministic), std::pow otherwise.
double power(double x, double n) noexcept {
    if (n >= 0.0 && n <= 4096.0 && n == std::floor(n))
        return integer_power(x, static_cast<unsigned>(n));
    return std::pow(x, n);
}

glm::dvec3 safe_normalize(const glm::dvec3& v) noexcept {
    const double len2 = glm::dot(v, v);
    if (!(len2 > 0.0)) return glm::dvec3(0.0);
    return v * (1.0 / std::sqrt(len2));  // one division, not three
}

}  // namespace

glm::dvec3 illuminate(const Lighting& lighting, const Material& material, const glm::dvec3& p,
                      const glm::dvec3& n) noexcept {
    glm::dvec3 intensity = lighting.ambient * material.ka;
    if (lighting.lights.empty()) return intensity;
    const glm::dvec3 v =
        lighting.perspective ? safe_normalize(lighting.eye - p) : lighting.view_to_eye;
    double point_factor = 1.0;
    if (lighting.attenuation) point_factor = 1.0 / (attenuation_distance(lighting, p) + lighting.k);
    for (std::size_t i = 0; i < lighting.lights.size(); ++i) {
        const Light& light = lighting.lights[i];
        glm::dvec3 l;
        double factor = 1.0;
        if (light.type == LightType::kPoint) {
            l = safe_normalize(light.position - p);
            factor = point_factor;
        } else {
            l = lighting.directional_l[i];
        }
        const double n_dot_l = glm::dot(n, l);
        if (!(n_dot_l > 0.0)) continue;  // light behind the surface: no diffuse, no specular
        double term_specular = 0.0;
        const glm::dvec3 r = 2.0 * n_dot_l * n - l;
        const double r_dot_v = glm::dot(r, v);
        // θ only matters for a W curve; acos is skipped for a constant Ks.
        const double w = material.w_curve.empty()
                             ? material.ks
                             : specular_w(material, std::acos(std::min(1.0, n_dot_l)) *
                                                        (180.0 / std::numbers::pi));
        if (r_dot_v > 0.0) {
            term_specular = w * power(r_dot_v, material.shininess);
        } else if (material.shininess == 0.0) {
            term_specular = w;  // max(0, R·V)^0 = 1
        }
        intensity += (factor * light.intensity) * (material.kd * n_dot_l + term_specular);
    }
    return intensity;
}

IlluminationKernel::IlluminationKernel(const Lighting& lighting, const Material& material)
    : ambient_(lighting.ambient * material.ka),
      eye_(lighting.eye),
      view_to_eye_(lighting.view_to_eye),
      kd_(material.kd),
      perspective_(lighting.perspective),
      attenuation_(lighting.attenuation),
      constant_w_(material.w_curve.empty()),
      k_(lighting.k),
      min_depth_(lighting.min_depth),
      ks_(material.ks),
      shininess_(material.shininess),
      integer_power_(material.shininess >= 0.0 && material.shininess <= 4096.0 &&
                             material.shininess == std::floor(material.shininess)
                         ? static_cast<int>(material.shininess)
                         : -1),
      material_(&material) {
    for (std::size_t i = 0; i < lighting.lights.size(); ++i) {
        const Light& light = lighting.lights[i];
        const bool point = light.type == LightType::kPoint;
        // 1 · Ip: the product illuminate() forms with factor = 1 is Ip exactly.
        lights_.push_back({point, light.position, point ? glm::dvec3(0.0) : lighting.directional_l[i],
                           light.intensity});
    }
}

}  // namespace shadelab::core
