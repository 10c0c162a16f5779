#include "core/transform/expression.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace shadelab::core {
namespace {

double eval(const std::string& s) {
    auto v = evaluate_expression(s);
    EXPECT_TRUE(v) << s << ": " << (v ? "" : v.error().message);
    return v ? *v : std::nan("");
}

TEST(Expression, StudentsSyntax) {
    EXPECT_DOUBLE_EQ(eval("sqrt(3)/2"), std::sqrt(3.0) / 2);
    EXPECT_DOUBLE_EQ(eval("-sqrt(3)/2"), -std::sqrt(3.0) / 2);
    EXPECT_DOUBLE_EQ(eval("17/25"), 0.68);
    EXPECT_DOUBLE_EQ(eval("(2*sqrt(3))/5"), 2 * std::sqrt(3.0) / 5);
    EXPECT_DOUBLE_EQ(eval("5 + (5*sqrt(3))/2"), 5 + 5 * std::sqrt(3.0) / 2);
    EXPECT_DOUBLE_EQ(eval("5/2 - 5*sqrt(3)/2"), 2.5 - 5 * std::sqrt(3.0) / 2);
    EXPECT_DOUBLE_EQ(eval("  -  ( 1 )  "), -1);
    EXPECT_DOUBLE_EQ(eval("0.5"), 0.5);
    EXPECT_DOUBLE_EQ(eval("2.25"), 2.25);
    EXPECT_DOUBLE_EQ(eval("2 - 3 - 4"), -5);   // left associative
    EXPECT_DOUBLE_EQ(eval("8 / 4 / 2"), 1);
    EXPECT_DOUBLE_EQ(eval("1 + 2 * 3"), 7);    // precedence
    EXPECT_DOUBLE_EQ(eval("--2"), 2);
    EXPECT_DOUBLE_EQ(eval("sqrt(sqrt(16))"), 2);
    EXPECT_DOUBLE_EQ(eval("sqrt(6)/4 + sqrt(2)/4"), (std::sqrt(6.0) + std::sqrt(2.0)) / 4);
}

TEST(Expression, RejectsEverythingElse) {
    for (const char* bad : {"", " ", "pi", "2**3", "2^3", "2sqrt(3)", "sqrt 3", "sqrt(-1)", "1/0",
                            "1/(2-2)", "(1", "1)", "1 2", "cos(0)", "1e", "1e+", "1e-3", "2.5E2", ".", "0x10",
                            "√3", "1,5", "nan", "inf", "1e400", "SQRT(2)", "3 +", "* 3"}) {
        auto v = evaluate_expression(bad);
        EXPECT_FALSE(v) << "'" << bad << "' gave " << (v ? *v : 0.0);
    }
    EXPECT_FALSE(evaluate_expression(std::string(300, '1')));
    EXPECT_FALSE(evaluate_expression(std::string(100, '(') + "1" + std::string(100, ')')));
    EXPECT_FALSE(evaluate_expression(std::string(100, '-') + "1"));
    EXPECT_TRUE(evaluate_expression(std::string(10, '(') + "1" + std::string(10, ')')));
}

}  // namespace
}  // namespace shadelab::core
