// The illumination model against the lecture's formula evaluated by hand.
#include "core/shading/illumination.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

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


// The renderer's inlined kernel must give illuminate()'s bits exactly (the images are compared
// byte for byte across versions): random points, normals, lights, materials and views.
TEST(Illumination, KernelIsBitIdenticalToTheModel) {
    std::mt19937_64 rng(20261215);
    std::uniform_real_distribution<double> u(-3.0, 3.0), c(0.0, 1.0);
    const double shininess[] = {0.0, 1.0, 7.0, 32.0, 200.0, 7.5, 5000.0};
    for (int trial = 0; trial < 400; ++trial) {
        Lighting lighting;
        lighting.ambient = {c(rng), c(rng), c(rng)};
        lighting.perspective = trial % 2 == 0;
        lighting.eye = {u(rng), u(rng), u(rng) + 4.0};
        lighting.view_to_eye = glm::normalize(glm::dvec3(u(rng), u(rng), 2.0));
        lighting.attenuation = trial % 3 != 0;
        lighting.k = 0.1 + c(rng);
        lighting.min_depth = c(rng);
        const int light_count = trial % 4;
        for (int i = 0; i < light_count; ++i) {
            Light light;
            light.type = (trial + i) % 2 == 0 ? LightType::kPoint : LightType::kDirectional;
            light.position = {u(rng), u(rng), u(rng)};
            light.direction = {u(rng), u(rng), u(rng) - 4.0};
            light.intensity = {c(rng), c(rng), c(rng)};
            lighting.lights.push_back(light);
        }
        finish_lighting(lighting);
        Material m;
        m.ka = {c(rng), c(rng), c(rng)};
        m.kd = {c(rng), c(rng), c(rng)};
        m.ks = c(rng);
        m.shininess = shininess[trial % 7];
        if (trial % 5 == 1) m.w_curve = {{0.0, 0.1}, {45.0, 0.3}, {90.0, 0.9}};
        const IlluminationKernel kernel(lighting, m);
        glm::dvec3 previous_p(0.0), previous_n(0.0), previous_expected = illuminate(lighting, m, previous_p, previous_n);
        for (int k = 0; k < 50; ++k) {
            const glm::dvec3 p{u(rng), u(rng), u(rng)};
            glm::dvec3 n{u(rng), u(rng), u(rng)};
            n = k % 10 == 0 ? glm::dvec3(0.0) : glm::normalize(n);
            const glm::dvec3 expected = illuminate(lighting, m, p, n);
            const glm::dvec3 got = kernel(p, n);
            for (int ch = 0; ch < 3; ++ch) {
                ASSERT_EQ(std::bit_cast<std::uint64_t>(got[ch]), std::bit_cast<std::uint64_t>(expected[ch]))
                    << "trial " << trial << " point " << k << " channel " << ch;
            }
            previous_p = p;
            previous_n = n;
            previous_expected = expected;
        }
    }
    // The eye at the point itself (|eye − P| = 0) and a light at the point.
    Lighting lighting;
    lighting.attenuation = true;
    lighting.lights = {Light{LightType::kPoint, {1, 2, 3}, {}, {1, 1, 1}}};
    finish_lighting(lighting);
    const Material m;
    const IlluminationKernel kernel(lighting, m);
    for (const glm::dvec3& p : {glm::dvec3(0.0), glm::dvec3(1, 2, 3)}) {
        const glm::dvec3 expected = illuminate(lighting, m, p, {0, 0, 1});
        const glm::dvec3 got = kernel(p, {0, 0, 1});
        for (int ch = 0; ch < 3; ++ch) {
            EXPECT_EQ(std::bit_cast<std::uint64_t>(got[ch]), std::bit_cast<std::uint64_t>(expected[ch]));
        }
    }
}

// integer_power against binary exponentiation written out with its first product by 1
// (result = 1, then result·x^(2^i) for each set bit i, lowest first), bit for bit, and against
// the product x·x·...·x within rounding, on random x (subnormal to huge) and every n the kernel
// takes (0..4096).
TEST(Illumination, IntegerPowerIsBinaryExponentiationBitForBit) {
    std::mt19937_64 rng(20261217);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    const double specials[] = {0.0, -0.0, 1.0, -1.0, 1e-310, 0.9999999, 1.0000001, 1e300};
    for (unsigned k = 0; k <= 4096; ++k) {
        for (int trial = 0; trial < 12; ++trial) {
            const double x = trial < 8 ? specials[trial] : u(rng);
            double result = 1.0, base = x;
            for (unsigned e = k; e != 0; e >>= 1) {
                if (e & 1u) result = result * base;
                base = base * base;
            }
            const double got = integer_power(x, k);
            EXPECT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(result))
                << "x = " << x << ", n = " << k;
        }
    }
    for (unsigned k = 0; k <= 40; ++k) {
        double product = 1.0;
        for (unsigned i = 0; i < k; ++i) product *= 0.97;
        EXPECT_NEAR(integer_power(0.97, k), product, 1e-14) << "n = " << k;
    }
}

}  // namespace
}  // namespace shadelab::core
