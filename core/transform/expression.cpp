#include "core/transform/expression.h"

#include <cctype>
#include <charconv>
#include <cmath>

namespace shadelab::core {

namespace {

class Parser {
public:
    explicit Parser(std::string_view text) : s_(text) {}

    Result<double> parse() {
        auto v = expression(0);
        if (!v) return v;
        skip_space();
        if (pos_ != s_.size()) return error("unexpected '" + std::string(1, s_[pos_]) + "'");
        return v;
    }

private:
    std::unexpected<Error> error(const std::string& what) const {
        return fail(ErrorCode::kInvalidArgument,
                    what + " at position " + std::to_string(pos_ + 1) +
                        " (allowed: numbers, sqrt(...), + - * / and parentheses)");
    }

    void skip_space() {
        while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    }

    bool eat(char c) {
        skip_space();
        if (pos_ < s_.size() && s_[pos_] == c) {
            ++pos_;
            return true;
        }
        return false;
    }

    Result<double> finite(double v) const {
        if (!std::isfinite(v)) return error("the value is not finite");
        return v;
    }

    // Build the value one precedence level at a time.
    Result<double> expression(int depth) {
        auto left = term(depth);
        if (!left) return left;
        double v = *left;
        for (;;) {
            if (eat('+')) {
                auto r = term(depth);
                if (!r) return r;
                v += *r;
            } else if (eat('-')) {
                auto r = term(depth);
                if (!r) return r;
                v -= *r;
            } else {
                return finite(v);
            }
        }
    }

    Result<double> term(int depth) {
        auto left = unary(depth);
        if (!left) return left;
        double v = *left;
        for (;;) {
            skip_space();
            // "**" is Python's power, which the syntax does not have: say so.
            if (pos_ + 1 < s_.size() && s_[pos_] == '*' && s_[pos_ + 1] == '*')
                return error("'**' is not allowed");
            if (eat('*')) {
                auto r = unary(depth);
                if (!r) return r;
                v *= *r;
            } else if (eat('/')) {
                auto r = unary(depth);
                if (!r) return r;
                if (*r == 0.0) return error("division by zero");
                v /= *r;
            } else {
                return finite(v);
            }
        }
    }

    Result<double> unary(int depth) {
        if (depth > kMaxExpressionDepth) return error("nesting too deep");
        if (eat('-')) {
            auto r = unary(depth + 1);
            if (!r) return r;
            return -*r;
        }
        if (eat('+')) return unary(depth + 1);
        return primary(depth);
    }

    Result<double> primary(int depth) {
        skip_space();
        if (pos_ >= s_.size()) return error("unexpected end");
        const char c = s_[pos_];
        if (c == '(') {
            ++pos_;
            auto v = expression(depth + 1);
            if (!v) return v;
            if (!eat(')')) return error("missing ')'");
            return v;
        }
        if (s_.substr(pos_, 4) == "sqrt") {
            pos_ += 4;
            if (!eat('(')) return error("sqrt needs '('");
            auto v = expression(depth + 1);
            if (!v) return v;
            if (!eat(')')) return error("missing ')'");
            if (*v < 0.0) return error("square root of a negative number");
            return std::sqrt(*v);
        }
        if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') return number();
        return error("unexpected '" + std::string(1, c) + "'");
    }

    Result<double> number() {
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
        return finite(v);
    }

    std::string_view s_;
    std::size_t pos_ = 0;
};

}  // namespace

Result<double> evaluate_expression(std::string_view text) {
    if (text.size() > kMaxExpressionLength)
        return fail(ErrorCode::kInvalidArgument,
                    "longer than " + std::to_string(kMaxExpressionLength) + " characters");
    return Parser(text).parse();
}

}  // namespace shadelab::core
