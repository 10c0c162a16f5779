#include "core/transform/transform_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/matrix.hpp>
#include <numbers>
#include <random>

namespace shadelab::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void expect_near_mat(const glm::dmat4& a, const glm::dmat4& b, double tol) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(entry(a, r, c), entry(b, r, c), tol) << "row " << r << " col " << c;
}

TEST(TransformStep, RotateXOfLecturePointByHand) {
    // R_x(60°)·(10, 0, 10): y' = y·cos60 − z·sin60 = −10·√3/2 = −5√3, z' = y·sin60 + z·cos60 = 5.
    const glm::dvec3 p = transform_point(rotate_x_matrix(60 * kDeg), {10, 0, 10});
    EXPECT_NEAR(p.x, 10.0, 1e-12);
    EXPECT_NEAR(p.y, -5.0 * std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(p.z, 5.0, 1e-12);
}

TEST(TransformStep, ElementaryMatricesAreTheTextbookRows) {
    const glm::dmat4 t = translate_matrix({1, 2, 3});
    EXPECT_EQ(entry(t, 0, 3), 1.0);
    EXPECT_EQ(entry(t, 1, 3), 2.0);
    EXPECT_EQ(entry(t, 2, 3), 3.0);
    EXPECT_EQ(entry(t, 3, 0), 0.0);
    const glm::dmat4 s = scale_matrix({2, 3, 4});
    EXPECT_EQ(entry(s, 0, 0), 2.0);
    EXPECT_EQ(entry(s, 1, 1), 3.0);
    EXPECT_EQ(entry(s, 2, 2), 4.0);
    // R_z(90°) maps x to y; R_y(90°) maps z to x; R_x(90°) maps y to z (right-handed).
    const glm::dvec3 a = transform_point(rotate_z_matrix(90 * kDeg), {1, 0, 0});
    EXPECT_EQ(a, glm::dvec3(0, 1, 0));
    const glm::dvec3 b = transform_point(rotate_y_matrix(90 * kDeg), {0, 0, 1});
    EXPECT_EQ(b, glm::dvec3(1, 0, 0));
    const glm::dvec3 c = transform_point(rotate_x_matrix(90 * kDeg), {0, 1, 0});
    EXPECT_EQ(c, glm::dvec3(0, 0, 1));
}

TEST(TransformStep, SnappedSinCosForMultiplesOf15) {
    for (int k = -48; k <= 48; ++k) {
        const auto sc = sin_cos(k * 15 * kDeg);
        EXPECT_NEAR(sc.sin, std::sin(k * 15 * kDeg), 1e-13) << k;
        EXPECT_NEAR(sc.cos, std::cos(k * 15 * kDeg), 1e-13) << k;
        ASSERT_TRUE(multiple_of_15_deg(k * 15 * kDeg));
        EXPECT_EQ(*multiple_of_15_deg(k * 15 * kDeg), k);
    }
    EXPECT_EQ(sin_cos(90 * kDeg).cos, 0.0);
    EXPECT_EQ(sin_cos(180 * kDeg).sin, 0.0);
    EXPECT_FALSE(multiple_of_15_deg(10 * kDeg));
    EXPECT_FALSE(multiple_of_15_deg(1.0));
}

TEST(TransformStep, ArbitraryAxisLecturePoint) {
    // (10, 0, 10) about the axis (0, 3, 4) by 60°: u = (0, 3/5, 4/5), Rodrigues
    // p' = p·cosθ + (u×p)·sinθ + u(u·p)(1 − cosθ); u·p = 8, u×p = (6, 8, −6)
    // p' = (5, 0, 5) + (3√3, 4√3, −3√3) + (0, 12/5, 16/5) = (5 + 3√3, 12/5 + 4√3, 41/5 − 3√3)
    //    ≈ (10.1962, 9.3282, 3.0038).
    const glm::dvec3 p = transform_point(rotate_axis_matrix({0, 3, 4}, 60 * kDeg), {10, 0, 10});
    EXPECT_NEAR(p.x, 5 + 3 * std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(p.y, 2.4 + 4 * std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(p.z, 8.2 - 3 * std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(p.x, 10.1962, 1e-4);
    EXPECT_NEAR(p.y, 9.3282, 1e-4);
    EXPECT_NEAR(p.z, 3.0038, 1e-4);
}

TEST(TransformStep, ThroughPointIsTranslateRotateTranslate) {
    const Rotate r = rotate_about(AxisKind::kX, 60 * kDeg, glm::dvec3(5, 5, 5));
    const auto steps = expand(TransformStep{r});
    ASSERT_EQ(steps.size(), 3u);
    EXPECT_EQ(std::get<Translate>(steps[0]).offset, glm::dvec3(-5, -5, -5));
    EXPECT_FALSE(std::get<Rotate>(steps[1]).through);
    EXPECT_EQ(std::get<Translate>(steps[2]).offset, glm::dvec3(5, 5, 5));
    const glm::dmat4 expected =
        translate_matrix({5, 5, 5}) * rotate_x_matrix(60 * kDeg) * translate_matrix({-5, -5, -5});
    expect_near_mat(step_matrix(r), expected, 0.0);
    expect_near_mat(compose(steps), expected, 1e-15);
    // The centre is fixed.
    const glm::dvec3 c = transform_point(step_matrix(r), {5, 5, 5});
    EXPECT_NEAR(glm::length(c - glm::dvec3(5, 5, 5)), 0.0, 1e-12);
}

TEST(TransformStep, ComposeActsInListOrder) {
    // Translate first, then scale: (1,0,0) -> (2,0,0) -> (6,0,0).
    const std::vector<TransformStep> steps = {Translate{{1, 0, 0}}, Scale{{3, 3, 3}}};
    EXPECT_EQ(transform_point(compose(steps), {1, 0, 0}), glm::dvec3(6, 0, 0));
    const std::vector<TransformStep> reversed = {Scale{{3, 3, 3}}, Translate{{1, 0, 0}}};
    EXPECT_EQ(transform_point(compose(reversed), {1, 0, 0}), glm::dvec3(4, 0, 0));
    EXPECT_EQ(compose({}), glm::dmat4(1.0));
}

TEST(TransformStep, RowConventionIsTheTranspose) {
    const glm::dmat4 m = step_matrix(rotate_about(AxisKind::kY, 0.3, glm::dvec3(1, 2, 3)));
    const glm::dmat4 row = to_convention(m, Convention::kRow);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(entry(row, r, c), entry(m, c, r));
    EXPECT_EQ(to_convention(m, Convention::kColumn), m);
}

double det3(const glm::dmat4& m) { return glm::determinant(glm::dmat3(m)); }

TEST(TransformStep, RandomRotationProperties) {
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> coord(-10, 10), angle(-7, 7);
    for (int i = 0; i < 4000; ++i) {
        const glm::dvec3 axis(coord(rng), coord(rng), coord(rng));
        if (glm::length(axis) < 1e-3) continue;
        const double a = angle(rng);
        const glm::dmat4 r = rotate_axis_matrix(axis, a);
        // Orthonormal with det = +1.
        expect_near_mat(glm::transpose(r) * r, glm::dmat4(1.0), 1e-12);
        EXPECT_NEAR(det3(r), 1.0, 1e-12);
        // R(θ)·R(−θ) = I.
        expect_near_mat(r * rotate_axis_matrix(axis, -a), glm::dmat4(1.0), 1e-12);
        // The axis is fixed.
        EXPECT_NEAR(glm::length(transform_point(r, axis) - axis), 0.0, 1e-9);
        // Left-handed is the rotation by −θ.
        const Rotate step = rotate_about(axis, a, glm::dvec3(coord(rng), coord(rng), coord(rng)));
        Rotate neg = step;
        neg.angle_rad = -a;
        expect_near_mat(step_matrix(step, Handedness::kLeft), step_matrix(neg), 1e-12);
    }
    // The named axes agree with Rodrigues about the unit axes.
    for (int i = 0; i < 1000; ++i) {
        const double a = angle(rng);
        expect_near_mat(rotate_x_matrix(a), rotate_axis_matrix({2, 0, 0}, a), 1e-15);
        expect_near_mat(rotate_y_matrix(a), rotate_axis_matrix({0, 3, 0}, a), 1e-15);
        expect_near_mat(rotate_z_matrix(a), rotate_axis_matrix({0, 0, 0.5}, a), 1e-15);
    }
}

TEST(TransformStep, TinyAndHugeAxesNormalize) {
    const glm::dmat4 a = rotate_axis_matrix({0, 0, 1e-200}, 0.5);
    const glm::dmat4 b = rotate_axis_matrix({0, 0, 1e200}, 0.5);
    expect_near_mat(a, rotate_z_matrix(0.5), 1e-15);
    expect_near_mat(b, rotate_z_matrix(0.5), 1e-15);
}

}  // namespace
}  // namespace shadelab::core
