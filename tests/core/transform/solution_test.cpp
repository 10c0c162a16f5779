#include "core/transform/solution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/matrix.hpp>
#include <numbers>
#include <random>
#include <string>

#include "core/transform/expression.h"

namespace shadelab::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const double kS2 = std::sqrt(2.0), kS3 = std::sqrt(3.0), kS6 = std::sqrt(6.0);

/// Evaluates the Python text of an exact entry with the expression evaluator.
double eval(const Surd& x) {
    auto v = evaluate_expression(to_python(x));
    EXPECT_TRUE(v) << to_python(x);
    return v ? *v : std::nan("");
}

void expect_point(const Solution& s, glm::dvec3 expected, double tol = 1e-12) {
    ASSERT_TRUE(s.point);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR((*s.point)[i], expected[i], tol) << "coordinate " << i;
    ASSERT_TRUE(s.point_exact);
    for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(eval((*s.point_exact)[static_cast<std::size_t>(i)]), expected[i], 1e-12);
}

/// Checks the composite's numbers and exact strings against hand-derived rows.
void expect_matrix(const Solution& s, const double (&m)[4][4], const char* const (&text)[4][4]) {
    ASSERT_TRUE(s.exact);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            EXPECT_NEAR(entry(s.matrix, r, c), m[r][c], 1e-12) << r << "," << c;
            EXPECT_EQ(to_python((*s.exact)[static_cast<std::size_t>(r * 4 + c)]), text[r][c])
                << r << "," << c;
        }
}

TransformProblem problem(TransformStep step, glm::dvec3 point) {
    TransformProblem p;
    p.steps = {step};
    p.point = point;
    return p;
}

// ---- The lecture's six problems, answers derived by hand ----------------------------------
//
// θ = 60°: cos θ = 1/2, sin θ = √3/2.
//
// 1.1  p = (10, 0, 10), R_x(60°) = [[1,0,0],[0,1/2,−√3/2],[0,√3/2,1/2]]:
//      y' = 0·1/2 − 10·√3/2 = −5√3, z' = 0·√3/2 + 10·1/2 = 5   →  (10, −5√3, 5).
TEST(Lecture, Variant1Problem1) {
    const Solution s = solve(problem(rotate_about(AxisKind::kX, 60 * kDeg), {10, 0, 10}));
    expect_point(s, {10, -5 * kS3, 5});
    const double m[4][4] = {
        {1, 0, 0, 0}, {0, 0.5, -kS3 / 2, 0}, {0, kS3 / 2, 0.5, 0}, {0, 0, 0, 1}};
    const char* const t[4][4] = {{"1", "0", "0", "0"},
                                 {"0", "1/2", "-sqrt(3)/2", "0"},
                                 {"0", "sqrt(3)/2", "1/2", "0"},
                                 {"0", "0", "0", "1"}};
    expect_matrix(s, m, t);
    EXPECT_EQ(to_python((*s.point_exact)[1]), "-5*sqrt(3)");
}

// 1.2  p = (10, 0, 10) about the x axis through c = (5, 5, 5): p − c = (5, −5, 5);
//      R_x: y = −5/2 − 5√3/2, z = −5√3/2 + 5/2; + c  →  (10, 5/2 − 5√3/2, 15/2 − 5√3/2).
//      Composite T(c)·R·T(−c): rotation part R_x, translation c − R·c with
//      R·c = (5, 5/2 − 5√3/2, 5√3/2 + 5/2), so t = (0, 5/2 + 5√3/2, 5/2 − 5√3/2).
TEST(Lecture, Variant1Problem2) {
    const Solution s =
        solve(problem(rotate_about(AxisKind::kX, 60 * kDeg, glm::dvec3(5, 5, 5)), {10, 0, 10}));
    expect_point(s, {10, 2.5 - 2.5 * kS3, 7.5 - 2.5 * kS3});
    const double m[4][4] = {{1, 0, 0, 0},
                            {0, 0.5, -kS3 / 2, 2.5 + 2.5 * kS3},
                            {0, kS3 / 2, 0.5, 2.5 - 2.5 * kS3},
                            {0, 0, 0, 1}};
    const char* const t[4][4] = {{"1", "0", "0", "0"},
                                 {"0", "1/2", "-sqrt(3)/2", "5/2 + (5*sqrt(3))/2"},
                                 {"0", "sqrt(3)/2", "1/2", "5/2 - (5*sqrt(3))/2"},
                                 {"0", "0", "0", "1"}};
    expect_matrix(s, m, t);
    // Steps in the order they act: T(−c), R_x, T(c).
    ASSERT_EQ(s.steps.size(), 3u);
    EXPECT_EQ(std::get<Translate>(s.steps[0].step).offset, glm::dvec3(-5, -5, -5));
    EXPECT_EQ(std::get<Translate>(s.steps[2].step).offset, glm::dvec3(5, 5, 5));
    EXPECT_EQ(to_python((*s.steps[0].exact)[3]), "-5");
}

// 1.3  p = (10, 0, 10) about the axis (0, 3, 4) (|v| = 5, u = (0, 3/5, 4/5)):
//      Rodrigues cI + s[u]× + (1 − c)uuᵀ with c = 1/2, s = √3/2, 1 − c = 1/2:
//      row 0: (1/2, −s·4/5, s·3/5)           = (1/2, −2√3/5, 3√3/10)
//      row 1: (s·4/5, 1/2 + 9/50, 12/50)     = (2√3/5, 17/25, 6/25)
//      row 2: (−s·3/5, 12/50, 1/2 + 16/50)   = (−3√3/10, 6/25, 41/50)
//      p' = (5 + 3√3, 4√3 + 12/5, 41/5 − 3√3) ≈ (10.1962, 9.3282, 3.0038).
TEST(Lecture, Variant1Problem3) {
    const Solution s = solve(problem(rotate_about(glm::dvec3(0, 3, 4), 60 * kDeg), {10, 0, 10}));
    expect_point(s, {5 + 3 * kS3, 4 * kS3 + 2.4, 8.2 - 3 * kS3});
    EXPECT_NEAR((*s.point)[0], 10.1962, 1e-4);
    EXPECT_NEAR((*s.point)[1], 9.3282, 1e-4);
    EXPECT_NEAR((*s.point)[2], 3.0038, 1e-4);
    const double m[4][4] = {{0.5, -2 * kS3 / 5, 3 * kS3 / 10, 0},
                            {2 * kS3 / 5, 0.68, 0.24, 0},
                            {-3 * kS3 / 10, 0.24, 0.82, 0},
                            {0, 0, 0, 1}};
    const char* const t[4][4] = {{"1/2", "-(2*sqrt(3))/5", "(3*sqrt(3))/10", "0"},
                                 {"(2*sqrt(3))/5", "17/25", "6/25", "0"},
                                 {"-(3*sqrt(3))/10", "6/25", "41/50", "0"},
                                 {"0", "0", "0", "1"}};
    expect_matrix(s, m, t);
}

// 2.1  p = (1, 1, 10), R_y(60°) = [[c,0,s],[0,1,0],[−s,0,c]]:
//      x' = 1/2 + 10·√3/2 = 1/2 + 5√3, y' = 1, z' = −√3/2 + 5  →  (1/2 + 5√3, 1, 5 − √3/2).
TEST(Lecture, Variant2Problem1) {
    const Solution s = solve(problem(rotate_about(AxisKind::kY, 60 * kDeg), {1, 1, 10}));
    expect_point(s, {0.5 + 5 * kS3, 1, 5 - kS3 / 2});
    const double m[4][4] = {
        {0.5, 0, kS3 / 2, 0}, {0, 1, 0, 0}, {-kS3 / 2, 0, 0.5, 0}, {0, 0, 0, 1}};
    const char* const t[4][4] = {{"1/2", "0", "sqrt(3)/2", "0"},
                                 {"0", "1", "0", "0"},
                                 {"-sqrt(3)/2", "0", "1/2", "0"},
                                 {"0", "0", "0", "1"}};
    expect_matrix(s, m, t);
}

// 2.2  p = (1, 1, 10) about the y axis ("ось U" read as Y) through c = (−5, −5, 5):
//      p − c = (6, 6, 5); R_y: x = 3 + 5√3/2, y = 6, z = −3√3 + 5/2;
//      + c  →  (−2 + 5√3/2, 1, 15/2 − 3√3).
//      Translation of the composite c − R·c: R·c = (−5/2 + 5√3/2, −5, 5√3/2 + 5/2),
//      t = (−5/2 − 5√3/2, 0, 5/2 − 5√3/2).
TEST(Lecture, Variant2Problem2) {
    const Solution s =
        solve(problem(rotate_about(AxisKind::kY, 60 * kDeg, glm::dvec3(-5, -5, 5)), {1, 1, 10}));
    expect_point(s, {-2 + 2.5 * kS3, 1, 7.5 - 3 * kS3});
    const double m[4][4] = {{0.5, 0, kS3 / 2, -2.5 - 2.5 * kS3},
                            {0, 1, 0, 0},
                            {-kS3 / 2, 0, 0.5, 2.5 - 2.5 * kS3},
                            {0, 0, 0, 1}};
    const char* const t[4][4] = {{"1/2", "0", "sqrt(3)/2", "-5/2 - (5*sqrt(3))/2"},
                                 {"0", "1", "0", "0"},
                                 {"-sqrt(3)/2", "0", "1/2", "5/2 - (5*sqrt(3))/2"},
                                 {"0", "0", "0", "1"}};
    expect_matrix(s, m, t);
}

// 2.3  p = (10, 0, 10) about the axis (0, 5, 5) (|v| = 5√2, u = (0, √2/2, √2/2)):
//      u·p = 5√2, u×p = (5√2, 5√2, −5√2);
//      p' = p·c + (u×p)·s + u(u·p)(1 − c) = (5, 0, 5) + (5√6/2, 5√6/2, −5√6/2) + (0, 5/2, 5/2)
//         = (5 + 5√6/2, 5/2 + 5√6/2, 15/2 − 5√6/2).
//      Matrix: u_y² = u_y·u_z = 1/2, s·u_y = √6/4:
//      [[1/2, −√6/4, √6/4], [√6/4, 3/4, 1/4], [−√6/4, 1/4, 3/4]].
TEST(Lecture, Variant2Problem3) {
    const Solution s = solve(problem(rotate_about(glm::dvec3(0, 5, 5), 60 * kDeg), {10, 0, 10}));
    expect_point(s, {5 + 2.5 * kS6, 2.5 + 2.5 * kS6, 7.5 - 2.5 * kS6});
    const double m[4][4] = {{0.5, -kS6 / 4, kS6 / 4, 0},
                            {kS6 / 4, 0.75, 0.25, 0},
                            {-kS6 / 4, 0.25, 0.75, 0},
                            {0, 0, 0, 1}};
    const char* const t[4][4] = {{"1/2", "-sqrt(6)/4", "sqrt(6)/4", "0"},
                                 {"sqrt(6)/4", "3/4", "1/4", "0"},
                                 {"-sqrt(6)/4", "1/4", "3/4", "0"},
                                 {"0", "0", "0", "1"}};
    expect_matrix(s, m, t);
}

TEST(Solution, NoExactFormWhereNoneExists) {
    // Axis (1, 2, 3) needs √14: the numbers come, the exact forms do not.
    Solution s = solve(problem(rotate_about(glm::dvec3(1, 2, 3), 60 * kDeg), {1, 0, 0}));
    EXPECT_FALSE(s.exact);
    EXPECT_FALSE(s.point_exact);
    EXPECT_FALSE(s.steps[0].exact);
    EXPECT_NEAR(glm::determinant(s.matrix), 1.0, 1e-12);
    // An angle of 10° is not a multiple of 15°.
    s = solve(problem(rotate_about(AxisKind::kZ, 10 * kDeg), {1, 0, 0}));
    EXPECT_FALSE(s.exact);
    EXPECT_NEAR((*s.point)[1], std::sin(10 * kDeg), 1e-15);
    // A point too big for 64-bit rationals: the matrix is exact, the point is not.
    s = solve(problem(rotate_about(AxisKind::kZ, 30 * kDeg), {1e300, 0, 0}));
    EXPECT_TRUE(s.exact);
    EXPECT_FALSE(s.point_exact);
    // Only the step without an exact form is null; the others keep theirs.
    TransformProblem p;
    p.steps = {Translate{{1, 2, 3}}, rotate_about(AxisKind::kX, 1.0)};
    s = solve(p);
    EXPECT_TRUE(s.steps[0].exact);
    EXPECT_FALSE(s.steps[1].exact);
    EXPECT_FALSE(s.exact);
}

TEST(Solution, OverflowGivesNullNotGarbage) {
    // Alternating rotations about (1, 2, 2) (denominators 3) and (1, 1, 2) (denominators 6) by
    // 15°: the denominators grow past 64 bits; the exact form is then unavailable, the numbers
    // still come and are still a rotation.
    TransformProblem p;
    for (int i = 0; i < 40; ++i) {
        p.steps.push_back(rotate_about(glm::dvec3(1, 2, 2), 15 * kDeg));
        p.steps.push_back(rotate_about(glm::dvec3(1, 1, 2), 15 * kDeg));
    }
    p.point = glm::dvec3(1, 2, 3);
    const Solution s = solve(p);
    EXPECT_FALSE(s.exact);
    EXPECT_FALSE(s.point_exact);
    EXPECT_TRUE(s.steps[0].exact);  // each step alone is still exact
    ASSERT_TRUE(s.point);
    EXPECT_NEAR(glm::length(*s.point), std::sqrt(14.0), 1e-12);
    EXPECT_NEAR(glm::determinant(glm::dmat3(s.matrix)), 1.0, 1e-12);
}

TEST(Solution, RowConventionTransposesAndKeepsThePoint) {
    TransformProblem p =
        problem(rotate_about(AxisKind::kX, 60 * kDeg, glm::dvec3(5, 5, 5)), {10, 0, 10});
    const Solution col = solve(p);
    p.convention = Convention::kRow;
    const Solution row = solve(p);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            EXPECT_EQ(entry(row.matrix, r, c), entry(col.matrix, c, r));
            EXPECT_EQ((*row.exact)[static_cast<std::size_t>(r * 4 + c)],
                      (*col.exact)[static_cast<std::size_t>(c * 4 + r)]);
        }
    EXPECT_EQ(row.column_composite, col.column_composite);
    EXPECT_EQ(*row.point, *col.point);
    // Row form: p' = p·M (first step leftmost: M = T(−c)ᵀ·Rᵀ·T(c)ᵀ).
    const double p_row[4] = {10, 0, 10, 1};
    for (int j = 0; j < 3; ++j) {
        double v = 0;
        for (int i = 0; i < 4; ++i) v += p_row[i] * entry(row.matrix, i, j);
        EXPECT_NEAR(v, (*col.point)[j], 1e-12);
    }
    // The translation sits in the last row.
    EXPECT_NEAR(entry(row.matrix, 3, 1), 2.5 + 2.5 * kS3, 1e-12);
}

// ---- Properties over thousands of random problems ----------------------------------------

struct RandomProblems {
    std::mt19937_64 rng{2024};
    int small(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
    glm::dvec3 vec(int lo, int hi) {
        return glm::dvec3(small(lo, hi), small(lo, hi), small(lo, hi));
    }
    TransformProblem next() {
        TransformProblem p;
        const int n = small(1, 4);
        for (int i = 0; i < n; ++i) {
            const double angle = small(-24, 24) * 15 * kDeg;
            std::optional<glm::dvec3> through;
            if (small(0, 1)) through = vec(-9, 9);
            switch (small(0, 5)) {
                case 0:
                    p.steps.push_back(rotate_about(AxisKind::kX, angle, through));
                    break;
                case 1:
                    p.steps.push_back(rotate_about(AxisKind::kY, angle, through));
                    break;
                case 2:
                    p.steps.push_back(rotate_about(AxisKind::kZ, angle, through));
                    break;
                case 3: {
                    glm::dvec3 axis = vec(-5, 5);
                    if (axis == glm::dvec3(0)) axis = glm::dvec3(1, 1, 1);
                    p.steps.push_back(rotate_about(axis, angle, through));
                    break;
                }
                case 4:
                    p.steps.push_back(Translate{vec(-9, 9)});
                    break;
                default:
                    p.steps.push_back(Scale{vec(1, 3)});
                    break;
            }
        }
        p.point = vec(-10, 10);
        p.convention = small(0, 1) ? Convention::kRow : Convention::kColumn;
        p.handedness = small(0, 1) ? Handedness::kLeft : Handedness::kRight;
        return p;
    }
};

TEST(SolutionProperties, ExactEqualsNumbersAndCompositeIsTheProductOfSteps) {
    RandomProblems gen;
    int exact_count = 0;
    for (int i = 0; i < 3000; ++i) {
        const TransformProblem p = gen.next();
        const Solution s = solve(p);
        // The composite is the product of the returned steps in the convention's order.
        glm::dmat4 prod(1.0);
        for (const auto& st : s.steps)
            prod = p.convention == Convention::kColumn ? st.matrix * prod : prod * st.matrix;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) ASSERT_NEAR(entry(prod, r, c), entry(s.matrix, r, c), 1e-9);
        // Row form is the transpose of column_composite.
        const glm::dmat4 col =
            p.convention == Convention::kRow ? glm::transpose(s.matrix) : s.matrix;
        ASSERT_EQ(col, s.column_composite);
        // Exact values and their text equal the numbers.
        for (const auto& st : s.steps) {
            if (!st.exact) continue;
            for (int k = 0; k < 16; ++k) {
                const double num = entry(st.matrix, k / 4, k % 4);
                ASSERT_NEAR((*st.exact)[static_cast<std::size_t>(k)].to_double(), num, 1e-12);
                ASSERT_NEAR(eval((*st.exact)[static_cast<std::size_t>(k)]), num, 1e-12);
            }
        }
        if (s.exact) {
            ++exact_count;
            for (int k = 0; k < 16; ++k) {
                const double num = entry(s.matrix, k / 4, k % 4);
                const double scale = std::max(1.0, std::fabs(num));
                ASSERT_NEAR(eval((*s.exact)[static_cast<std::size_t>(k)]), num, 1e-12 * scale);
            }
        }
        if (s.point_exact)
            for (int k = 0; k < 3; ++k) {
                const double num = (*s.point)[k];
                ASSERT_NEAR(eval((*s.point_exact)[static_cast<std::size_t>(k)]), num,
                            1e-12 * std::max(1.0, std::fabs(num)));
            }
    }
    EXPECT_GT(exact_count, 1000);  // most random problems of this kind have exact forms
}

TEST(SolutionProperties, RotationsOrthonormalLeftHandedIsMinusTheta) {
    RandomProblems gen;
    for (int i = 0; i < 3000; ++i) {
        glm::dvec3 axis = gen.vec(-5, 5);
        if (axis == glm::dvec3(0)) continue;
        const double a = gen.small(-24, 24) * 15 * kDeg;
        TransformProblem p = problem(rotate_about(axis, a), gen.vec(-10, 10));
        const Solution s = solve(p);
        const glm::dmat3 r(s.matrix);
        const glm::dmat3 rtr = glm::transpose(r) * r;
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) ASSERT_NEAR(rtr[c][k], c == k ? 1.0 : 0.0, 1e-12);
        ASSERT_NEAR(glm::determinant(r), 1.0, 1e-12);
        if (s.exact) {
            // Exactly orthonormal: RᵀR = I in the field.
            const ExactMatrix rt = exact_transpose(*s.exact);
            const auto prod = exact_multiply(rt, *s.exact);
            ASSERT_TRUE(prod);
            ASSERT_EQ(*prod, exact_identity());
        }
        TransformProblem left = p;
        left.handedness = Handedness::kLeft;
        TransformProblem minus = problem(rotate_about(axis, -a), *p.point);
        const Solution sl = solve(left), sm = solve(minus);
        for (int k = 0; k < 16; ++k)
            ASSERT_NEAR(entry(sl.matrix, k / 4, k % 4), entry(sm.matrix, k / 4, k % 4), 1e-15);
        if (sl.exact) {
            ASSERT_EQ(*sl.exact, *sm.exact);
        }
        // R(θ)·R(−θ) = I.
        const glm::dmat4 id = s.matrix * sm.matrix;
        for (int k = 0; k < 16; ++k)
            ASSERT_NEAR(entry(id, k / 4, k % 4), k % 5 == 0 ? 1.0 : 0.0, 1e-12);
    }
}

}  // namespace
}  // namespace shadelab::core
