#pragma once
/// \file
/// The arithmetic students write matrix entries in. Numbers (integers and decimals such as 0.5;
/// no exponents), `pi` (or `π`), `sqrt(...)`, `cos(...)` and `sin(...)` of radians, or of degrees
/// written with a `deg` or `°` suffix (`sin(60deg)`, `cos(45°)`; the suffix multiplies by π/180
/// wherever it stands), binary `+ - * /` (`·` reads as `*`, `−` U+2212 as `-`), unary `+ -` and
/// parentheses, with the usual precedence; white space is ignored. Nothing else: no `**` or `^`,
/// no other names, no implicit products ("2sqrt(3)"), no `√`.
///
/// Teaching note. A recursive-descent parser, one function per precedence level
/// (expression := term {(+|-) term}; term := unary {(*|/) unary}; unary := (+|-) unary | postfix;
/// postfix := primary [deg | °]; primary := number | pi | name(expression) | (expression)). It
/// evaluates as it goes, twice over: in double, and exactly where it can — a value of the field
/// Q(√2, √3) (exact_number.h), or a rational multiple of π, so that cos(pi/3) is exactly 1/2 and
/// sin(45deg) exactly √2/2 (sin and cos of multiples of 15°, square roots of rationals whose
/// square-free part is 1, 2, 3 or 6). Where the exact value does not exist (cos(1), sqrt(5), π
/// itself) the double is the answer.

#include <optional>
#include <string>
#include <string_view>

#include "core/common/result.h"
#include "core/transform/exact_number.h"

namespace shadelab::core {

/// Longest text accepted, and deepest nesting of parentheses, calls and unary signs.
inline constexpr std::size_t kMaxExpressionLength = 256;
inline constexpr int kMaxExpressionDepth = 32;

/// A value read: the number, and the exact element of Q(√2, √3) when there is one.
struct ExpressionValue {
    double value = 0.0;
    std::optional<Surd> exact;
};

/// The value of `text`, or kInvalidArgument with a message naming the first problem, its
/// position and the text read up to it (division by zero, the root of a negative number, a
/// non-finite value are errors too).
Result<ExpressionValue> read_expression(std::string_view text);

/// read_expression(text)'s number only.
Result<double> evaluate_expression(std::string_view text);

}  // namespace shadelab::core
