#include "core/transform/check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/matrix.hpp>
#include <numbers>
#include <random>

#include "tests/core/transform/matrices_by_hand.h"

namespace shadelab::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

using testing::rodrigues_by_hand;
using testing::rows_of;
using testing::translation_by_hand;

glm::dmat4 rx_by_hand(double a) {
    glm::dmat4 m(1.0);
    m[1][1] = std::cos(a);
    m[2][1] = -std::sin(a);
    m[1][2] = std::sin(a);
    m[2][2] = std::cos(a);
    return m;
}

glm::dvec3 apply(const glm::dmat4& m, glm::dvec3 p) { return glm::dvec3(m * glm::dvec4(p, 1.0)); }

CheckResult run(const TransformProblem& p, const StudentAnswer& a, double tol = 1e-3) {
    return check_answer(p, solve_numeric(p), a, tol);
}

std::vector<std::string_view> codes(const CheckResult& r) {
    std::vector<std::string_view> out;
    for (auto m : r.diagnosis) out.push_back(mistake_code(m));
    return out;
}

bool has(const CheckResult& r, Mistake m) {
    return std::find(r.diagnosis.begin(), r.diagnosis.end(), m) != r.diagnosis.end();
}

// Lecture 1.2: about x through c = (5, 5, 5) by 60°, point (10, 0, 10).
TransformProblem lecture_1_2(Convention conv = Convention::kColumn) {
    TransformProblem p;
    p.steps = {rotate_about(AxisKind::kX, 60 * kDeg, glm::dvec3(5, 5, 5))};
    p.point = glm::dvec3(10, 0, 10);
    p.convention = conv;
    return p;
}

// Lecture 1.3: about the axis (0, 3, 4) by 60°.
TransformProblem lecture_1_3() {
    TransformProblem p;
    p.steps = {rotate_about(glm::dvec3(0, 3, 4), 60 * kDeg)};
    p.point = glm::dvec3(10, 0, 10);
    return p;
}

TEST(Check, RightAnswerScoresOne) {
    const TransformProblem p = lecture_1_2();
    const glm::dmat4 m =
        translation_by_hand({5, 5, 5}) * rx_by_hand(60 * kDeg) * translation_by_hand({-5, -5, -5});
    const CheckResult r = run(p, {rows_of(m), apply(m, {10, 0, 10})});
    EXPECT_TRUE(r.correct);
    EXPECT_EQ(grade(p, solve_numeric(p), {rows_of(m), apply(m, {10, 0, 10})}, r, 1e-3, {}).score,
              1.0);
    EXPECT_TRUE(r.wrong.empty());
    EXPECT_TRUE(r.diagnosis.empty());
    EXPECT_LT(r.max_abs_error, 1e-12);
    // Rounded to 3 decimals as students do: still right at tolerance 1e-3.
    auto rounded = rows_of(m);
    for (auto& v : rounded) v = std::round(v * 1000) / 1000;
    EXPECT_TRUE(run(p, {rounded, apply(m, {10, 0, 10})}).correct);
    EXPECT_FALSE(run(p, {rounded, apply(m, {10, 0, 10})}, 1e-6).correct);
    // The problem asks for the point: a right matrix alone is not correct.
    const CheckResult no_point = run(p, {rows_of(m), std::nullopt});
    EXPECT_FALSE(no_point.correct);
    EXPECT_EQ(no_point.parts, std::vector<Part>{Part::kPointMissing});
    EXPECT_TRUE(no_point.diagnosis.empty());
}

TEST(Check, WrongEntriesAndScore) {
    const TransformProblem p = lecture_1_2();
    const glm::dmat4 m =
        translation_by_hand({5, 5, 5}) * rx_by_hand(60 * kDeg) * translation_by_hand({-5, -5, -5});
    auto a = rows_of(m);
    a[1 * 4 + 2] += 1.0;  // row 1, column 2
    const StudentAnswer answer{a, apply(m, {10, 0, 10})};
    const CheckResult r = run(p, answer);
    EXPECT_FALSE(r.correct);
    ASSERT_EQ(r.wrong.size(), 1u);
    EXPECT_EQ(r.wrong[0].index, 6);
    EXPECT_NEAR(r.wrong[0].expected, -std::sqrt(3.0) / 2, 1e-12);
    // Per entry over the 15 that carry information (the fixed row left out).
    const Credit c = grade(p, solve_numeric(p), answer, r, 1e-3, {});
    EXPECT_NEAR(c.score, 14.0 / 15.0, 1e-15);
    EXPECT_EQ(c.entries_right, 14);
    ASSERT_EQ(c.lost.size(), 1u);
    EXPECT_EQ(c.lost[0].kind, LossKind::kEntriesWrong);
    EXPECT_NEAR(r.max_abs_error, 1.0, 1e-12);
    EXPECT_TRUE(r.diagnosis.empty()) << "an arbitrary error matches no known mistake";
}

TEST(Check, Transposed) {
    const TransformProblem p = lecture_1_2();
    const glm::dmat4 m =
        translation_by_hand({5, 5, 5}) * rx_by_hand(60 * kDeg) * translation_by_hand({-5, -5, -5});
    const CheckResult r = run(p, {rows_of(glm::transpose(m)), std::nullopt});
    EXPECT_FALSE(r.correct);
    EXPECT_EQ(codes(r), std::vector<std::string_view>{"transposed"});
    // The same answer is right in the row convention.
    EXPECT_TRUE(run(lecture_1_2(Convention::kRow),
                    {rows_of(glm::transpose(m)), apply(m, {10, 0, 10})})
                    .correct);
}

TEST(Check, AngleSign) {
    const TransformProblem p = lecture_1_2();
    const glm::dmat4 m =
        translation_by_hand({5, 5, 5}) * rx_by_hand(-60 * kDeg) * translation_by_hand({-5, -5, -5});
    const CheckResult r = run(p, {rows_of(m), apply(m, {10, 0, 10})});
    EXPECT_TRUE(has(r, Mistake::kAngleSign));
    EXPECT_FALSE(has(r, Mistake::kTransposed));  // the translation column is not transposed
    // For a rotation about the origin, the transpose is the inverse: both are named.
    TransformProblem q;
    q.steps = {rotate_about(AxisKind::kX, 60 * kDeg)};
    const CheckResult r2 = run(q, {rows_of(rx_by_hand(-60 * kDeg)), std::nullopt});
    EXPECT_TRUE(has(r2, Mistake::kAngleSign));
    EXPECT_TRUE(has(r2, Mistake::kTransposed));
    // Only the point given: the point of the opposite rotation.
    const CheckResult r3 = run(p, {std::nullopt, apply(m, {10, 0, 10})});
    EXPECT_EQ(codes(r3), std::vector<std::string_view>{"angle_sign"});
}

TEST(Check, RadiansForDegrees) {
    const TransformProblem p = lecture_1_2();
    const glm::dmat4 m =
        translation_by_hand({5, 5, 5}) * rx_by_hand(60.0) * translation_by_hand({-5, -5, -5});
    const CheckResult r = run(p, {rows_of(m), apply(m, {10, 0, 10})});
    EXPECT_EQ(codes(r), std::vector<std::string_view>{"radians_for_degrees"});
}

TEST(Check, TranslationOrder) {
    const TransformProblem p = lecture_1_2();
    // T(−c)·R·T(c) instead of T(c)·R·T(−c).
    const glm::dmat4 m =
        translation_by_hand({-5, -5, -5}) * rx_by_hand(60 * kDeg) * translation_by_hand({5, 5, 5});
    const CheckResult r = run(p, {rows_of(m), apply(m, {10, 0, 10})});
    EXPECT_EQ(codes(r), std::vector<std::string_view>{"translation_order"});
    // A list multiplied in the reverse order: scale then translate was asked.
    TransformProblem q;
    q.steps = {Scale{{2, 2, 2}}, Translate{{1, 0, 0}}};
    q.point = glm::dvec3(1, 1, 1);
    glm::dmat4 s(2.0);
    s[3][3] = 1.0;
    const glm::dmat4 wrong = s * translation_by_hand({1, 0, 0});  // translate acting first
    const CheckResult r2 = run(q, {rows_of(wrong), apply(wrong, {1, 1, 1})});
    EXPECT_EQ(codes(r2), std::vector<std::string_view>{"translation_order"});
}

TEST(Check, AxisNotNormalized) {
    const TransformProblem p = lecture_1_3();
    const glm::dmat4 m = rodrigues_by_hand({0, 3, 4}, 60 * kDeg);
    const CheckResult r = run(p, {rows_of(m), apply(m, {10, 0, 10})});
    EXPECT_EQ(codes(r), std::vector<std::string_view>{"axis_not_normalized"});
    // Normalized by hand, it is right.
    const glm::dmat4 good = rodrigues_by_hand({0, 0.6, 0.8}, 60 * kDeg);
    EXPECT_TRUE(run(p, {rows_of(good), apply(good, {10, 0, 10})}).correct);
}

TEST(Check, MistakesThatChangeNothingAreNotApplicable) {
    // A unit axis cannot be "not normalized"; no through point, no translation order.
    TransformProblem p;
    p.steps = {rotate_about(AxisKind::kZ, 30 * kDeg)};
    EXPECT_FALSE(answer_with_mistake(p, Mistake::kAxisNotNormalized));
    EXPECT_FALSE(answer_with_mistake(p, Mistake::kTranslationOrder));
    p.steps = {Translate{{1, 2, 3}}};
    EXPECT_FALSE(answer_with_mistake(p, Mistake::kAngleSign));
    EXPECT_FALSE(answer_with_mistake(p, Mistake::kRadiansForDegrees));
}

TEST(Check, EachMistakeRecognisedOverRandomProblems) {
    std::mt19937_64 rng(99);
    auto small = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    int named[5] = {};
    for (int i = 0; i < 1500; ++i) {
        TransformProblem p;
        const int k = small(1, 11);  // 15°..165°, never 0 or 180
        glm::dvec3 axis(small(-4, 4), small(-4, 4), small(-4, 4));
        if (std::fabs(glm::length(axis) - 1.0) < 1e-9 || axis == glm::dvec3(0)) axis = {1, 2, 2};
        const glm::dvec3 c(small(1, 9), small(-9, 9), small(-9, 9));
        // A centre on the axis makes T(c)·R·T(−c) = T(−c)·R·T(c): that is no mistake.
        if (glm::length(glm::cross(axis, c)) < 1e-9) continue;
        p.steps = {rotate_about(axis, k * 15 * kDeg, c)};
        p.point = glm::dvec3(small(-9, 9), small(-9, 9), small(-9, 9));
        const glm::dvec3 u = glm::normalize(axis);
        const double a = k * 15 * kDeg;
        // Each mistaken answer built by hand.
        const glm::dmat4 right =
            translation_by_hand(c) * rodrigues_by_hand(u, a) * translation_by_hand(-c);
        const glm::dmat4 built[5] = {
            glm::transpose(right),
            translation_by_hand(c) * rodrigues_by_hand(u, -a) * translation_by_hand(-c),
            translation_by_hand(c) * rodrigues_by_hand(u, k * 15.0) * translation_by_hand(-c),
            translation_by_hand(-c) * rodrigues_by_hand(u, a) * translation_by_hand(c),
            translation_by_hand(c) * rodrigues_by_hand(axis, a) * translation_by_hand(-c),
        };
        const Mistake kinds[5] = {Mistake::kTransposed, Mistake::kAngleSign,
                                  Mistake::kRadiansForDegrees, Mistake::kTranslationOrder,
                                  Mistake::kAxisNotNormalized};
        EXPECT_TRUE(run(p, {rows_of(right), apply(right, *p.point)}).correct);
        for (int m = 0; m < 5; ++m) {
            const glm::dvec3 point = m == 0 ? apply(right, *p.point) : apply(built[m], *p.point);
            const CheckResult r = run(p, {rows_of(built[m]), point});
            ASSERT_FALSE(r.correct) << m;
            ASSERT_TRUE(has(r, kinds[m])) << "mistake " << m << " problem " << i;
            ++named[m];
        }
    }
    for (int m = 0; m < 5; ++m) EXPECT_GT(named[m], 1400);
}

TEST(Check, TwoMistakesAtOnceAreBothNamed) {
    std::mt19937_64 rng(31);
    auto small = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    for (int i = 0; i < 500; ++i) {
        TransformProblem p;
        const int k = small(1, 11);
        const glm::dvec3 axis(small(1, 4), small(-4, 4), small(1, 4));  // never of length 1
        const glm::dvec3 c(small(1, 9), small(-9, 9), small(-9, 9));
        // A centre on the axis makes T(c)·R·T(−c) = T(−c)·R·T(c): that is no mistake.
        if (glm::length(glm::cross(axis, c)) < 1e-9) continue;
        p.steps = {rotate_about(axis, k * 15 * kDeg, c)};
        p.point = glm::dvec3(small(-9, 9), small(-9, 9), small(-9, 9));
        const glm::dvec3 u = glm::normalize(axis);
        const double a = k * 15 * kDeg;
        // Built by hand: the row form of the opposite rotation; the radian angle with the
        // translations swapped; the raw axis with the opposite angle.
        const glm::dmat4 opposite =
            translation_by_hand(c) * rodrigues_by_hand(u, -a) * translation_by_hand(-c);
        const glm::dmat4 transposed_sign = glm::transpose(opposite);
        const glm::dmat4 radians_order =
            translation_by_hand(-c) * rodrigues_by_hand(u, k * 15.0) * translation_by_hand(c);
        const glm::dmat4 raw_sign =
            translation_by_hand(c) * rodrigues_by_hand(axis, -a) * translation_by_hand(-c);
        using Codes = std::vector<std::string_view>;
        EXPECT_EQ(codes(run(p, {rows_of(transposed_sign), apply(opposite, *p.point)})),
                  (Codes{"transposed", "angle_sign"}))
            << i;
        EXPECT_EQ(codes(run(p, {rows_of(radians_order), apply(radians_order, *p.point)})),
                  (Codes{"radians_for_degrees", "translation_order"}))
            << i;
        EXPECT_EQ(codes(run(p, {rows_of(raw_sign), apply(raw_sign, *p.point)})),
                  (Codes{"angle_sign", "axis_not_normalized"}))
            << i;
    }
}

}  // namespace
}  // namespace shadelab::core
