#include "core/transform/expression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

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
    EXPECT_DOUBLE_EQ(eval("2 - 3 - 4"), -5);  // left associative
    EXPECT_DOUBLE_EQ(eval("8 / 4 / 2"), 1);
    EXPECT_DOUBLE_EQ(eval("1 + 2 * 3"), 7);  // precedence
    EXPECT_DOUBLE_EQ(eval("--2"), 2);
    EXPECT_DOUBLE_EQ(eval("sqrt(sqrt(16))"), 2);
    EXPECT_DOUBLE_EQ(eval("sqrt(6)/4 + sqrt(2)/4"), (std::sqrt(6.0) + std::sqrt(2.0)) / 4);
}

TEST(Expression, RejectsEverythingElse) {
    for (const char* bad :
         {"",   " ",   "tan(1)",  "2**3",   "2^3",   "2sqrt(3)", "sqrt 3", "sqrt(-1)", "1/0", "1/(2-2)",
          "(1", "1)",  "1 2", "cos 0", "1e",    "1e+",      "1e-3",   "2.5E2",    ".",   "0x10",
          "√3", "1,5", "nan", "inf",    "1e400", "SQRT(2)",  "3 +",    "* 3"}) {
        auto v = evaluate_expression(bad);
        EXPECT_FALSE(v) << "'" << bad << "' gave " << (v ? *v : 0.0);
    }
    EXPECT_FALSE(evaluate_expression(std::string(300, '1')));
    EXPECT_FALSE(evaluate_expression(std::string(100, '(') + "1" + std::string(100, ')')));
    EXPECT_FALSE(evaluate_expression(std::string(100, '-') + "1"));
    EXPECT_TRUE(evaluate_expression(std::string(10, '(') + "1" + std::string(10, ')')));
}

TEST(Expression, TrigonometryPiAndDegrees) {
    // Exactly in Q(√2, √3) where the value is there; the number otherwise.
    auto exact = [](const std::string& s) {
        auto v = read_expression(s);
        EXPECT_TRUE(v) << s << ": " << (v ? "" : v.error().message);
        return v && v->exact ? to_python(*v->exact) : std::string("none");
    };
    EXPECT_EQ(exact("cos(pi/3)"), "1/2");
    EXPECT_EQ(exact("sin(60deg)"), "sqrt(3)/2");
    EXPECT_EQ(exact("-sin(45°)"), "-sqrt(2)/2");
    EXPECT_EQ(exact("cos(60 deg)"), "1/2");
    EXPECT_EQ(exact("cos(π/4)"), "sqrt(2)/2");
    EXPECT_EQ(exact("sin(pi/12)"), "-sqrt(2)/4 + sqrt(6)/4");
    EXPECT_EQ(exact("cos(2*pi/3) + sin(pi/6)"), "0");
    EXPECT_EQ(exact("cos(0)"), "1");
    EXPECT_EQ(exact("sqrt(8)"), "2*sqrt(2)");
    EXPECT_EQ(exact("sqrt(3/4)"), "sqrt(3)/2");
    EXPECT_EQ(exact("1/(1 + sqrt(2))"), "-1 + sqrt(2)");
    EXPECT_EQ(exact("1/(sqrt(2) + sqrt(3))"), "-sqrt(2) + sqrt(3)");
    EXPECT_EQ(exact("5/2 − 5·sqrt(3)/2"), "5/2 - (5*sqrt(3))/2");
    EXPECT_EQ(exact("0.1 + 0.2"), "3/10");
    EXPECT_EQ(exact("pi"), "none");
    EXPECT_EQ(exact("cos(1)"), "none");
    EXPECT_EQ(exact("sqrt(5)"), "none");
    EXPECT_DOUBLE_EQ(eval("pi"), std::numbers::pi);
    EXPECT_DOUBLE_EQ(eval("cos(1)"), std::cos(1.0));
    EXPECT_DOUBLE_EQ(eval("cos(60)"), std::cos(60.0));  // radians, as written
    EXPECT_DOUBLE_EQ(eval("60deg"), std::numbers::pi / 3);
    EXPECT_DOUBLE_EQ(eval("sin(10deg)"), std::sin(10 * std::numbers::pi / 180));
    EXPECT_DOUBLE_EQ(eval("sqrt(5)"), std::sqrt(5.0));
    // What was read is shown.
    auto bad = read_expression("cos(pi/3");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("read so far: \"cos(pi/3\""), std::string::npos)
        << bad.error().message;
    bad = read_expression("tan(1)");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("unknown name 'tan'"), std::string::npos);
    bad = read_expression("2pi");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("'*'"), std::string::npos);
    EXPECT_FALSE(read_expression("cos(" + std::string(40, '(') + "1" + std::string(40, ')') + ")"));
}

}  // namespace
}  // namespace shadelab::core
