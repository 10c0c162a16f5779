#include "core/transform/exact_number.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "core/transform/expression.h"

namespace shadelab::core {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

TEST(Rational, ReducesAndNormalizesSign) {
    const Rational r = Rational::fraction(6, -8);
    EXPECT_EQ(r.num(), -3);
    EXPECT_EQ(r.den(), 4);
    EXPECT_FALSE(Rational::fraction(1, 0).exact());
    const Rational s = Rational::fraction(1, 3) + Rational::fraction(1, 6);
    EXPECT_EQ(s, Rational::fraction(1, 2));
    EXPECT_EQ(Rational::fraction(2, 3) * Rational::fraction(9, 4), Rational::fraction(3, 2));
    EXPECT_EQ(Rational(5) - Rational(7), Rational(-2));
    EXPECT_EQ(Rational(1) / Rational(3), Rational::fraction(1, 3));
    EXPECT_FALSE((Rational(1) / Rational(0)).exact());
}

TEST(Rational, OverflowIsInexactNotWrong) {
    const Rational big(kMax / 2 + 1);
    EXPECT_FALSE((big * Rational(2)).exact());
    EXPECT_FALSE((big + big).exact());
    EXPECT_FALSE((Rational::fraction(1, kMax) + Rational::fraction(1, kMax - 1)).exact());
    EXPECT_FALSE(Rational(std::numeric_limits<std::int64_t>::min()).exact());
    // Inexact is sticky.
    EXPECT_FALSE((Rational::inexact() * Rational(0)).exact());
    EXPECT_FALSE((Rational::inexact() + Rational(1)).exact());
    // Products that cross-reduce stay exact.
    EXPECT_EQ(Rational::fraction(kMax, 3) * Rational::fraction(3, kMax), Rational(1));
}

TEST(Rational, FromDoubleReadsTheShortestDecimal) {
    EXPECT_EQ(Rational::from_double(0.1), Rational::fraction(1, 10));
    EXPECT_EQ(Rational::from_double(-2.5), Rational::fraction(-5, 2));
    EXPECT_EQ(Rational::from_double(10.0), Rational(10));
    EXPECT_EQ(Rational::from_double(-0.0), Rational(0));
    EXPECT_EQ(Rational::from_double(1e-5), Rational::fraction(1, 100000));
    EXPECT_EQ(Rational::from_double(1.5e10), Rational(15000000000));
    EXPECT_FALSE(Rational::from_double(1e300).exact());
    EXPECT_FALSE(Rational::from_double(1e-300).exact());
    EXPECT_FALSE(Rational::from_double(std::nan("")).exact());
}

TEST(Surd, FieldArithmetic) {
    const Surd r2 = Surd::times_sqrt(1, 2), r3 = Surd::times_sqrt(1, 3),
               r6 = Surd::times_sqrt(1, 6);
    EXPECT_EQ(r2 * r2, Surd(2));
    EXPECT_EQ(r3 * r3, Surd(3));
    EXPECT_EQ(r2 * r3, r6);
    EXPECT_EQ(r2 * r6, Surd::times_sqrt(2, 3));
    EXPECT_EQ(r3 * r6, Surd::times_sqrt(3, 2));
    EXPECT_EQ(r6 * r6, Surd(6));
    // (1 + √2)(1 − √2) = −1.
    EXPECT_EQ((Surd(1) + r2) * (Surd(1) - r2), Surd(-1));
    EXPECT_NEAR((Surd(1) + r2 + r3 + r6).to_double(),
                1 + std::sqrt(2.0) + std::sqrt(3.0) + std::sqrt(6.0), 1e-15);
}

/// An independent product: the 16 basis products written out as a table (the lecture's field
/// Q(√2, √3)), each coefficient a 128-bit fraction reduced at the end.
__extension__ typedef __int128 I128;  // GCC and Clang; __extension__ keeps -Wpedantic quiet
struct Frac128 {
    I128 num = 0, den = 1;
};
Frac128 add128(Frac128 a, Frac128 b) { return {a.num * b.den + b.num * a.den, a.den * b.den}; }
bool same(Frac128 f, const Rational& r) {
    return f.num * r.den() == static_cast<I128>(r.num()) * f.den;
}

TEST(Surd, ProductMatchesTheBasisTable) {
    // basis[i]·basis[j] = factor · basis[target], for the basis 1, √2, √3, √6.
    struct Cell {
        int factor, target;
    };
    const Cell table[4][4] = {{{1, 0}, {1, 1}, {1, 2}, {1, 3}},
                              {{1, 1}, {2, 0}, {1, 3}, {2, 2}},
                              {{1, 2}, {1, 3}, {3, 0}, {3, 1}},
                              {{1, 3}, {2, 2}, {3, 1}, {6, 0}}};
    std::uint64_t state = 12345;
    auto next = [&state](int n) {  // xorshift, deterministic
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        return static_cast<int>(state % static_cast<std::uint64_t>(n));
    };
    for (int trial = 0; trial < 20000; ++trial) {
        std::array<std::int64_t, 4> an{}, ad{}, bn{}, bd{};
        for (int i = 0; i < 4; ++i) {
            // Half the coefficients zero, as in rotation matrices.
            an[i] = next(2) ? 0 : next(41) - 20;
            ad[i] = 1 + next(12);
            bn[i] = next(2) ? 0 : next(41) - 20;
            bd[i] = 1 + next(12);
        }
        auto surd = [](const auto& n, const auto& d) {
            return Surd(Rational::fraction(n[0], d[0]), Rational::fraction(n[1], d[1]),
                        Rational::fraction(n[2], d[2]), Rational::fraction(n[3], d[3]));
        };
        const Surd got = surd(an, ad) * surd(bn, bd);
        std::array<Frac128, 4> want{};
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                const Cell c = table[i][j];
                want[c.target] = add128(want[c.target],
                                        {static_cast<I128>(an[i]) * bn[j] * c.factor,
                                         static_cast<I128>(ad[i]) * bd[j]});
            }
        ASSERT_TRUE(got.exact());
        for (int k = 0; k < 4; ++k) ASSERT_TRUE(same(want[k], got.coef(k))) << trial << " " << k;
    }
    // Inexact operands stay inexact, zero or not.
    const Surd bad(Rational::inexact());
    EXPECT_FALSE((bad * Surd(0)).exact());
    EXPECT_FALSE((Surd(0) * bad).exact());
    EXPECT_FALSE((Surd::times_sqrt(1, 2) * Surd(0, 0, 0, Rational::inexact())).exact());
}

TEST(Surd, SinCosOfMultiplesOf15MatchTheNumbers) {
    for (long long k = -30; k <= 30; ++k) {
        const double a = static_cast<double>(k) * 15.0 * std::numbers::pi / 180.0;
        EXPECT_NEAR(cos_15_multiple(k).to_double(), std::cos(a), 1e-15) << k;
        EXPECT_NEAR(sin_15_multiple(k).to_double(), std::sin(a), 1e-15) << k;
        // sin² + cos² = 1 exactly.
        const Surd s = sin_15_multiple(k), c = cos_15_multiple(k);
        EXPECT_EQ(s * s + c * c, Surd(1)) << k;
    }
    EXPECT_EQ(to_python(cos_15_multiple(2)), "sqrt(3)/2");
    EXPECT_EQ(to_python(sin_15_multiple(1)), "-sqrt(2)/4 + sqrt(6)/4");
}

TEST(Surd, InverseSqrtOfAxisLengths) {
    EXPECT_EQ(*inverse_sqrt(25), Surd(Rational::fraction(1, 5)));                  // (0, 3, 4)
    EXPECT_EQ(*inverse_sqrt(50), Surd::times_sqrt(Rational::fraction(1, 10), 2));  // (0, 5, 5)
    EXPECT_EQ(*inverse_sqrt(3), Surd::times_sqrt(Rational::fraction(1, 3), 3));    // (1, 1, 1)
    EXPECT_EQ(*inverse_sqrt(6), Surd::times_sqrt(Rational::fraction(1, 6), 6));    // (1, 1, 2)
    EXPECT_EQ(*inverse_sqrt(Rational::fraction(1, 4)), Surd(2));
    EXPECT_EQ(*inverse_sqrt(Rational::fraction(1, 2)), Surd::times_sqrt(1, 2));
    EXPECT_FALSE(inverse_sqrt(14));  // (1, 2, 3) needs √14
    EXPECT_FALSE(inverse_sqrt(5));
    EXPECT_FALSE(inverse_sqrt(0));
    EXPECT_FALSE(inverse_sqrt(-4));
}

TEST(Surd, PythonAndLatexText) {
    EXPECT_EQ(to_python(Surd(0)), "0");
    EXPECT_EQ(to_python(Surd(Rational::fraction(17, 25))), "17/25");
    EXPECT_EQ(to_python(Surd::times_sqrt(Rational::fraction(-1, 2), 3)), "-sqrt(3)/2");
    EXPECT_EQ(to_python(Surd::times_sqrt(Rational::fraction(2, 5), 3)), "(2*sqrt(3))/5");
    EXPECT_EQ(to_python(Surd(5) + Surd::times_sqrt(Rational::fraction(5, 2), 3)),
              "5 + (5*sqrt(3))/2");
    EXPECT_EQ(
        to_python(Surd(Rational::fraction(5, 2)) - Surd::times_sqrt(Rational::fraction(5, 2), 3)),
        "5/2 - (5*sqrt(3))/2");
    EXPECT_EQ(to_python(Surd::times_sqrt(-3, 2)), "-3*sqrt(2)");
    EXPECT_EQ(to_python(Surd::times_sqrt(1, 6)), "sqrt(6)");
    EXPECT_EQ(to_latex(Surd::times_sqrt(Rational::fraction(-1, 2), 3)), "-\\frac{\\sqrt{3}}{2}");
    EXPECT_EQ(to_latex(Surd(5) + Surd::times_sqrt(Rational::fraction(5, 2), 3)),
              "5 + \\frac{5\\sqrt{3}}{2}");
    EXPECT_EQ(to_latex(Surd(Rational::fraction(17, 25))), "\\frac{17}{25}");
    EXPECT_EQ(to_latex(Surd::times_sqrt(2, 6)), "2\\sqrt{6}");
}

TEST(Surd, TextEvaluatesBackToTheNumber) {
    // Random elements with small coefficients: the Python text, parsed back by the evaluator,
    // gives the number.
    std::uint64_t state = 7;
    auto next = [&] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return static_cast<std::int64_t>((state >> 33) % 41) - 20;
    };
    for (int i = 0; i < 3000; ++i) {
        Surd x;
        for (int k : Surd::kRadicands) {
            const std::int64_t d = next();
            x = x + Surd::times_sqrt(Rational::fraction(next(), d == 0 ? 1 : d), k);
        }
        const auto v = evaluate_expression(to_python(x));
        ASSERT_TRUE(v) << to_python(x) << ": " << v.error().message;
        EXPECT_NEAR(*v, x.to_double(), 1e-12) << to_python(x);
    }
}

}  // namespace
}  // namespace shadelab::core
