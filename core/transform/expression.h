#pragma once
/// \file
/// The arithmetic students write matrix entries in: the syntax of the exact forms this service
/// prints, as Python and SymPy read it. Numbers (integers and, as a convenience, decimals such as 0.5; no exponents),
/// `sqrt(...)`, binary `+ - * /`, unary `+ -` and parentheses, with the usual precedence;
/// white space is ignored. Nothing else: no `**`, no `pi`, no implicit products ("2sqrt(3)").
///
/// Teaching note. A recursive-descent parser, one function per precedence level
/// (expression := term {(+|-) term}; term := unary {(*|/) unary}; unary := (+|-) unary | primary;
/// primary := number | sqrt(expression) | (expression)), evaluating in double as it goes.

#include <string>
#include <string_view>

#include "core/common/result.h"

namespace shadelab::core {

/// Longest text accepted, and deepest nesting of parentheses and unary signs.
inline constexpr std::size_t kMaxExpressionLength = 256;
inline constexpr int kMaxExpressionDepth = 32;

/// The value of `text`, or kInvalidArgument with a message naming the first problem and its
/// position (division by zero, the root of a negative number, a non-finite value are errors).
Result<double> evaluate_expression(std::string_view text);

}  // namespace shadelab::core
