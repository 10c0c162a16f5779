// The illumination model against the lecture's formula evaluated by hand.
#include "core/shading/illumination.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace shadelab::core {
namespace {

TEST(Illumination, MatchesTheFormulaByHand) {
    // N = +z, light at (0, 3, 4) from P = origin: L = (0, 0.6, 0.8), N·L = 0.8,
    // R = 2·0.8·N − L = (0, −0.6, 0.8). Viewer at (0, 0, 10): V = +z, R·V = 0.8.
    Lighting lighting;
    lighting.ambient = {0.1, 0.2, 0.3};
    lighting.lights = {Light{LightType::kPoint, {0, 3, 4}, {}, {1.0, 0.5, 0.25}}};
    lighting.eye = {0, 0, 10};
    finish_lighting(lighting);
    Material m;
    m.ka = {1.0, 0.5, 0.0};
    m.kd = {0.5, 0.5, 0.5};
    m.ks = 0.4;
    m.shininess = 3;
    const glm::dvec3 i = illuminate(lighting, m, {0, 0, 0}, {0, 0, 1});
    const double spec = 0.4 * std::pow(0.8, 3);
    EXPECT_NEAR(i.r, 0.1 * 1.0 + 1.0 * (0.5 * 0.8 + spec), 1e-12);
    EXPECT_NEAR(i.g, 0.2 * 0.5 + 0.5 * (0.5 * 0.8 + spec), 1e-12);
    EXPECT_NEAR(i.b, 0.0 + 0.25 * (0.5 * 0.8 + spec), 1e-12);
}

TEST(Illumination, AttenuationDividesByDistancePlusK) {
    Lighting lighting;
    lighting.lights = {Light{LightType::kPoint, {0, 0, 5}, {}, {1, 1, 1}}};
    lighting.eye = {0, 0, 8};
    lighting.attenuation = true;
    lighting.k = 2.0;
    finish_lighting(lighting);
    Material m;
    m.ka = glm::dvec3(0.0);
    m.kd = glm::dvec3(1.0);
    m.ks = 0.0;
    // Perspective: d = |eye − P| = 8; N·L = 1.
    EXPECT_NEAR(illuminate(lighting, m, {0, 0, 0}, {0, 0, 1}).r, 1.0 / (8.0 + 2.0), 1e-12);
    // Parallel: d = depth(P) − min depth; view towards −z from z = 8, nearest vertex at z = 1.
    lighting.perspective = false;
    lighting.view_to_eye = {0, 0, 1};
    lighting.min_depth = 7.0;
    EXPECT_NEAR(attenuation_distance(lighting, {0, 0, 0}), 1.0, 1e-12);
    EXPECT_NEAR(illuminate(lighting, m, {0, 0, 0}, {0, 0, 1}).r, 1.0 / (1.0 + 2.0), 1e-12);
    // Directional lights are not attenuated.
    lighting.lights = {Light{LightType::kDirectional, {}, {0, 0, -1}, {1, 1, 1}}};
    finish_lighting(lighting);
    EXPECT_NEAR(illuminate(lighting, m, {0, 0, 0}, {0, 0, 1}).r, 1.0, 1e-12);
}

TEST(Illumination, NoSpecularWhereTheLightIsBehind) {
    Lighting lighting;
    lighting.lights = {Light{LightType::kDirectional, {}, {0, 0, 1}, {1, 1, 1}}};  // travels +z
    lighting.eye = {0, 0, 10};
    finish_lighting(lighting);
    Material m;
    m.ka = glm::dvec3(0.0);
    m.ks = 1.0;
    m.shininess = 0;  // cos^0 would be 1 everywhere
    EXPECT_EQ(illuminate(lighting, m, {0, 0, 0}, {0, 0, 1}), glm::dvec3(0.0));
    // Grazing: N·L = 0 exactly.
    lighting.lights[0].direction = {1, 0, 0};
    finish_lighting(lighting);
    EXPECT_EQ(illuminate(lighting, m, {0, 0, 0}, {0, 0, 1}), glm::dvec3(0.0));
}

TEST(Illumination, WCurveIsPiecewiseLinearAndConstantBeyondItsEnds) {
    Material m;
    m.w_curve = {{10, 0.1}, {60, 0.3}, {90, 1.0}};
    EXPECT_DOUBLE_EQ(specular_w(m, 0), 0.1);
    EXPECT_DOUBLE_EQ(specular_w(m, 10), 0.1);
    EXPECT_NEAR(specular_w(m, 35), 0.2, 1e-15);
    EXPECT_DOUBLE_EQ(specular_w(m, 60), 0.3);
    EXPECT_NEAR(specular_w(m, 75), 0.65, 1e-15);
    EXPECT_DOUBLE_EQ(specular_w(m, 120), 1.0);
    m.w_curve.clear();
    m.ks = 0.7;
    EXPECT_DOUBLE_EQ(specular_w(m, 45), 0.7);
}

TEST(Illumination, WCurveUsesTheIncidenceAngle) {
    // θ = 60° between L and N: W = 0.3 from the curve; V along R so cos^n = 1.
    Lighting lighting;
    const double s = std::sqrt(3.0) / 2.0;
    lighting.lights = {Light{LightType::kDirectional, {}, {-s, 0, -0.5}, {1, 1, 1}}};
    lighting.perspective = false;
    lighting.view_to_eye = glm::normalize(glm::dvec3(-s, 0, 0.5));  // R = 2(N·L)N − L
    finish_lighting(lighting);
    Material m;
    m.ka = glm::dvec3(0.0);
    m.kd = glm::dvec3(0.0);
    m.w_curve = {{0, 0.1}, {60, 0.3}, {90, 1.0}};
    m.shininess = 50;
    EXPECT_NEAR(illuminate(lighting, m, {0, 0, 0}, {0, 0, 1}).r, 0.3, 1e-9);
}

}  // namespace
}  // namespace shadelab::core
