#include "core/transform/expression.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>

namespace shadelab::core {

namespace {

/// A value as it is built: the double always; exactly, either an element of Q(√2, √3)
/// (`field`) or a rational multiple of π (`pi`), or neither.
struct Value {
    double v = 0.0;
    std::optional<Surd> field;
    std::optional<Rational> pi;
};

bool is_rational(const Surd& s) {
    return s.coef(1).is_zero() && s.coef(2).is_zero() && s.coef(3).is_zero();
}

Value exact_field(Surd s, double v) {
    Value out{v, std::nullopt, std::nullopt};
    if (s.exact()) out.field = s;
    return out;
}

Value exact_pi(Rational r, double v) {
    Value out{v, std::nullopt, std::nullopt};
    if (r.exact()) out.pi = r;
    return out;
}

/// 0 as a multiple of π (0 + r·π stays a multiple of π).
bool is_zero_field(const Value& a) { return a.field && a.field->is_zero(); }

Value add(const Value& a, const Value& b) {
    const double v = a.v + b.v;
    if (a.field && b.field) return exact_field(*a.field + *b.field, v);
    if (a.pi && b.pi) return exact_pi(*a.pi + *b.pi, v);
    if (a.pi && is_zero_field(b)) return exact_pi(*a.pi, v);
    if (b.pi && is_zero_field(a)) return exact_pi(*b.pi, v);
    return {v, std::nullopt, std::nullopt};
}

Value negate(const Value& a) {
    Value out{-a.v, std::nullopt, std::nullopt};
    if (a.field) out.field = -*a.field;
    if (a.pi) out.pi = -*a.pi;
    return out;
}

Value multiply(const Value& a, const Value& b) {
    const double v = a.v * b.v;
    if (a.field && b.field) return exact_field(*a.field * *b.field, v);
    if (a.field && b.pi && is_rational(*a.field)) return exact_pi(a.field->coef(0) * *b.pi, v);
    if (b.field && a.pi && is_rational(*b.field)) return exact_pi(b.field->coef(0) * *a.pi, v);
    return {v, std::nullopt, std::nullopt};
}

/// a / b for b ≠ 0.
Value divide(const Value& a, const Value& b) {
    const double v = a.v / b.v;
    if (a.field && b.field)
        if (auto inv = inverse(*b.field)) return exact_field(*a.field * *inv, v);
    if (a.pi && b.field && is_rational(*b.field)) return exact_pi(*a.pi / b.field->coef(0), v);
    if (a.pi && b.pi) return exact_field(Surd(*a.pi / *b.pi), v);
    return {v, std::nullopt, std::nullopt};
}

/// The multiple k of 15° that r·π is, when r·12 is an integer.
std::optional<long long> fifteen_degree_steps(const Rational& r) {
    if (!r.exact()) return std::nullopt;
    std::int64_t twelve_num = 0;
    if (__builtin_mul_overflow(r.num(), std::int64_t{12}, &twelve_num)) return std::nullopt;
    if (twelve_num % r.den() != 0) return std::nullopt;
    return twelve_num / r.den();
}

class Parser {
  public:
    explicit Parser(std::string_view text) : s_(text) {}

    Result<Value> parse() {
        auto v = expression(0);
        if (!v) return v;
        skip_space();
        if (pos_ != s_.size()) return unexpected_here();
        return v;
    }

  private:
    std::unexpected<Error> error(const std::string& what) const {
        std::string msg = what + " at position " + std::to_string(pos_ + 1);
        if (pos_ > 0) msg += " (read so far: \"" + std::string(s_.substr(0, pos_)) + "\")";
        return fail(ErrorCode::kInvalidArgument,
                    msg + "; allowed: numbers, pi, sqrt(...), cos(...), sin(...), 60deg or 60°, "
                          "+ - * / and parentheses");
    }

    std::unexpected<Error> unexpected_here() const {
        const char c = s_[pos_];
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '(' || at("π") || at("√"))
            return error("a product needs '*' (write 2*sqrt(3), 2*pi)");
        if (c == '^') return error("'^' is not allowed");
        return error("unexpected '" + std::string(1, c) + "'");
    }

    bool at(std::string_view token) const { return s_.substr(pos_, token.size()) == token; }

    void skip_space() {
        while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    }

    /// Consumes `token` (after white space) when it is next.
    bool eat(std::string_view token) {
        skip_space();
        if (!at(token)) return false;
        pos_ += token.size();
        return true;
    }

    bool eat_minus() { return eat("-") || eat("−"); }
    bool eat_times() { return eat("*") || eat("·"); }

    Result<Value> finite(Value v) const {
        if (!std::isfinite(v.v)) return error("the value is not finite");
        return v;
    }

    // Build the value one precedence level at a time.
    Result<Value> expression(int depth) {
        auto left = term(depth);
        if (!left) return left;
        Value v = *left;
        for (;;) {
            if (eat("+")) {
                auto r = term(depth);
                if (!r) return r;
                v = add(v, *r);
            } else if (eat_minus()) {
                auto r = term(depth);
                if (!r) return r;
                v = add(v, negate(*r));
            } else {
                return finite(v);
            }
        }
    }

    Result<Value> term(int depth) {
        auto left = unary(depth);
        if (!left) return left;
        Value v = *left;
        for (;;) {
            skip_space();
            // "**" is Python's power, which the syntax does not have: say so.
            if (at("**")) return error("'**' is not allowed");
            if (eat_times()) {
                auto r = unary(depth);
                if (!r) return r;
                v = multiply(v, *r);
            } else if (eat("/")) {
                auto r = unary(depth);
                if (!r) return r;
                if (r->v == 0.0) return error("division by zero");
                v = divide(v, *r);
            } else {
                return finite(v);
            }
        }
    }

    Result<Value> unary(int depth) {
        if (depth > kMaxExpressionDepth) return error("nesting too deep");
        if (eat_minus()) {
            auto r = unary(depth + 1);
            if (!r) return r;
            return negate(*r);
        }
        if (eat("+")) return unary(depth + 1);
        return postfix(depth);
    }

    /// A primary, then an optional degree sign: the value times π/180.
    Result<Value> postfix(int depth) {
        auto v = primary(depth);
        if (!v) return v;
        skip_space();
        const bool deg = (at("deg") && !std::isalpha(static_cast<unsigned char>(
                                           pos_ + 3 < s_.size() ? s_[pos_ + 3] : ' '))) ||
                         at("°");
        if (!deg) return v;
        pos_ += at("°") ? std::string_view("°").size() : 3;
        const double rad = v->v * std::numbers::pi / 180.0;
        if (v->field && is_rational(*v->field))
            return exact_pi(v->field->coef(0) / Rational(180), rad);
        return Value{rad, std::nullopt, std::nullopt};
    }

    /// `name(` was read: the argument and the closing parenthesis.
    Result<Value> argument(int depth, std::string_view name) {
        if (!eat("(")) return error(std::string(name) + " needs '('");
        auto v = expression(depth + 1);
        if (!v) return v;
        if (!eat(")")) return error("missing ')'");
        return v;
    }

    Result<Value> primary(int depth) {
        skip_space();
        if (pos_ >= s_.size()) return error("unexpected end");
        const char c = s_[pos_];
        if (c == '(') {
            ++pos_;
            auto v = expression(depth + 1);
            if (!v) return v;
            if (!eat(")")) return error("missing ')'");
            return v;
        }
        if (eat("π")) return exact_pi(Rational(1), std::numbers::pi);
        if (at("√")) return error("'√' is not allowed (write sqrt(3))");
        if (std::isalpha(static_cast<unsigned char>(c))) return named(depth);
        if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return number();
        return error("unexpected '" + std::string(1, c) + "'");
    }

    Result<Value> named(int depth) {
        const std::size_t start = pos_;
        while (pos_ < s_.size() && std::isalpha(static_cast<unsigned char>(s_[pos_]))) ++pos_;
        const std::string_view name = s_.substr(start, pos_ - start);
        if (name == "pi") return exact_pi(Rational(1), std::numbers::pi);
        if (name == "sqrt") {
            auto v = argument(depth, name);
            if (!v) return v;
            if (v->v < 0.0) return error("square root of a negative number");
            const double root = std::sqrt(v->v);
            if (v->field && is_rational(*v->field)) {
                const Rational& r = v->field->coef(0);
                if (r.is_zero()) return exact_field(Surd(0), 0.0);
                if (auto inv = inverse_sqrt(r)) return exact_field(*inv * Surd(r), root);
            }
            return Value{root, std::nullopt, std::nullopt};
        }
        if (name == "cos" || name == "sin") {
            const bool is_cos = name == "cos";
            auto v = argument(depth, name);
            if (!v) return v;
            std::optional<long long> k;
            if (v->pi) k = fifteen_degree_steps(*v->pi);
            if (is_zero_field(*v)) k = 0;
            if (k) {
                const Surd s = is_cos ? cos_15_multiple(*k) : sin_15_multiple(*k);
                return exact_field(s, s.to_double());
            }
            return Value{is_cos ? std::cos(v->v) : std::sin(v->v), std::nullopt, std::nullopt};
        }
        pos_ = start;
        return error("unknown name '" + std::string(name.substr(0, 16)) +
                     "' (names: pi, sqrt, cos, sin, deg)");
    }

    Result<Value> number() {
        // digits [. digits]: scanned here so that from_chars sees only that.
        const std::size_t start = pos_;
        auto digits = [&] {
            std::size_t n = 0;
            while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) {
                ++pos_;
                ++n;
            }
            return n;
        };
        std::size_t n = digits();
        if (pos_ < s_.size() && s_[pos_] == '.') {
            ++pos_;
            n += digits();
        }
        if (n == 0) return error("a number needs digits");
        // No exponent: "1e-3" is not how exact values are written (JSON numbers cover it).
        if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E'))
            return error("exponents are not allowed (write 1/1000, or send a JSON number)");
        double v = 0.0;
        const auto res = std::from_chars(s_.data() + start, s_.data() + pos_, v);
        if (res.ec != std::errc() || res.ptr != s_.data() + pos_) return error("bad number");
        if (!std::isfinite(v)) return error("the value is not finite");
        return exact_field(Surd(Rational::from_double(v)), v);
    }

    std::string_view s_;
    std::size_t pos_ = 0;
};

}  // namespace

Result<ExpressionValue> read_expression(std::string_view text) {
    if (text.size() > kMaxExpressionLength)
        return fail(ErrorCode::kInvalidArgument,
                    "longer than " + std::to_string(kMaxExpressionLength) + " characters");
    auto v = Parser(text).parse();
    if (!v) return std::unexpected(v.error());
    ExpressionValue out;
    if (v->field && v->field->exact()) {
        out.exact = *v->field;
        out.value = v->field->to_double();
    } else {
        out.value = v->v;
    }
    return out;
}

Result<double> evaluate_expression(std::string_view text) {
    auto v = read_expression(text);
    if (!v) return std::unexpected(v.error());
    return v->value;
}

}  // namespace shadelab::core
