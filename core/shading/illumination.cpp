#include "core/shading/illumination.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "core/shading/lanes.h"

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

glm::dvec3 illuminate(const Lighting& lighting, const Material& material, const glm::dvec3& p,
                      const glm::dvec3& n) noexcept {
    return IlluminationKernel(lighting, material)(p, n);
}

glm::dvec3 IlluminationKernel::operator()(const glm::dvec3& p, const glm::dvec3& n) const noexcept {
    const LaneVec3<Lane1> i = shade(LaneVec3<Lane1>{p.x, p.y, p.z}, LaneVec3<Lane1>{n.x, n.y, n.z});
    return {i[0].v, i[1].v, i[2].v};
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
