#include "core/transform/exact_number.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>

namespace shadelab::core {

namespace {

constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();

bool mul(std::int64_t a, std::int64_t b, std::int64_t& out) {
    return !__builtin_mul_overflow(a, b, &out) && out != kMin;
}
bool add(std::int64_t a, std::int64_t b, std::int64_t& out) {
    return !__builtin_add_overflow(a, b, &out) && out != kMin;
}

/// ⌊√v⌋ for v ≥ 0.
std::int64_t isqrt(std::int64_t v) {
    auto s = static_cast<std::int64_t>(std::sqrt(static_cast<double>(v)));
    std::int64_t sq = 0;
    while (s > 0 && (!mul(s, s, sq) || sq > v)) --s;
    while (mul(s + 1, s + 1, sq) && sq <= v) ++s;
    return s;
}

constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kSqrt3 = 1.7320508075688772;
constexpr double kSqrt6 = 2.449489742783178;

}  // namespace

// ---- Rational ------------------------------------------------------------------------------

Rational Rational::inexact() {
    Rational r;
    r.num_ = 0;
    r.den_ = 0;
    return r;
}

Rational Rational::fraction(std::int64_t num, std::int64_t den) {
    if (den == 0 || num == kMin || den == kMin) return inexact();
    if (den < 0) {
        num = -num;
        den = -den;
    }
    const std::int64_t g = std::gcd(num, den);  // > 0 since den > 0
    Rational r;
    r.num_ = num / g;
    r.den_ = den / g;
    return r;
}

Rational Rational::from_double(double x) {
    if (!std::isfinite(x)) return inexact();
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
    if (res.ec != std::errc()) return inexact();
    // Parse [-]digits[.digits][e[+-]digits].
    const char* p = buf;
    const char* end = res.ptr;
    bool negative = false;
    if (p < end && *p == '-') {
        negative = true;
        ++p;
    }
    std::int64_t mantissa = 0;
    int scale = 0;
    bool in_fraction = false;
    for (; p < end && *p != 'e'; ++p) {
        if (*p == '.') {
            in_fraction = true;
            continue;
        }
        if (!mul(mantissa, 10, mantissa) || !add(mantissa, *p - '0', mantissa)) return inexact();
        if (in_fraction) --scale;
    }
    if (p < end && *p == 'e') {
        int e = 0;
        const auto er = std::from_chars(p + 1 + (p[1] == '+' ? 1 : 0), end, e);
        if (er.ec != std::errc()) return inexact();
        scale += e;
    }
    if (negative) mantissa = -mantissa;
    std::int64_t pow10 = 1;
    for (int i = 0; i < std::abs(scale); ++i)
        if (!mul(pow10, 10, pow10)) return inexact();
    if (scale >= 0) {
        std::int64_t n = 0;
        if (!mul(mantissa, pow10, n)) return inexact();
        return Rational(n);
    }
    return fraction(mantissa, pow10);
}

double Rational::to_double() const noexcept {
    if (!exact()) return std::numeric_limits<double>::quiet_NaN();
    return static_cast<double>(num_) / static_cast<double>(den_);
}

Rational operator+(const Rational& a, const Rational& b) {
    if (!a.exact() || !b.exact()) return Rational::inexact();
    if (a.num_ == 0) return b;
    if (b.num_ == 0) return a;
    // a/b + c/d with g = gcd(b, d): (a·(d/g) + c·(b/g)) / (b/g·d).
    const std::int64_t g = std::gcd(a.den_, b.den_);
    std::int64_t x = 0, y = 0, n = 0, d = 0;
    if (!mul(a.num_, b.den_ / g, x) || !mul(b.num_, a.den_ / g, y) || !add(x, y, n) ||
        !mul(a.den_ / g, b.den_, d))
        return Rational::inexact();
    return Rational::fraction(n, d);
}

Rational operator-(const Rational& a) {
    if (!a.exact()) return a;
    Rational r = a;
    r.num_ = -a.num_;  // num_ != INT64_MIN by construction
    return r;
}

Rational operator-(const Rational& a, const Rational& b) { return a + (-b); }

Rational operator*(const Rational& a, const Rational& b) {
    if (!a.exact() || !b.exact()) return Rational::inexact();
    if (a.num_ == 0 || b.num_ == 0) return Rational(0);
    // Cross-reduce first so that products stay small: (a/g1)(c/g2) / ((b/g2)(d/g1)).
    const std::int64_t g1 = std::gcd(a.num_, b.den_);
    const std::int64_t g2 = std::gcd(b.num_, a.den_);
    std::int64_t n = 0, d = 0;
    if (!mul(a.num_ / g1, b.num_ / g2, n) || !mul(a.den_ / g2, b.den_ / g1, d))
        return Rational::inexact();
    Rational r;
    r.num_ = n;
    r.den_ = d;
    return r;
}

Rational operator/(const Rational& a, const Rational& b) {
    if (!a.exact() || !b.exact() || b.num_ == 0) return Rational::inexact();
    return a * Rational::fraction(b.den_, b.num_);
}

// ---- Surd ----------------------------------------------------------------------------------

Surd Surd::times_sqrt(Rational r, int k) {
    Surd s;
    switch (k) {
        case 1:
            s.c_[0] = r;
            break;
        case 2:
            s.c_[1] = r;
            break;
        case 3:
            s.c_[2] = r;
            break;
        case 6:
            s.c_[3] = r;
            break;
        default:
            s.c_[0] = Rational::inexact();
            break;
    }
    return s;
}

bool Surd::exact() const noexcept {
    return c_[0].exact() && c_[1].exact() && c_[2].exact() && c_[3].exact();
}

bool Surd::is_zero() const noexcept {
    return c_[0].is_zero() && c_[1].is_zero() && c_[2].is_zero() && c_[3].is_zero();
}

double Surd::to_double() const noexcept {
    return c_[0].to_double() + c_[1].to_double() * kSqrt2 + c_[2].to_double() * kSqrt3 +
           c_[3].to_double() * kSqrt6;
}

Surd operator+(const Surd& a, const Surd& b) {
    return {a.c_[0] + b.c_[0], a.c_[1] + b.c_[1], a.c_[2] + b.c_[2], a.c_[3] + b.c_[3]};
}

Surd operator-(const Surd& a) { return {-a.c_[0], -a.c_[1], -a.c_[2], -a.c_[3]}; }

Surd operator-(const Surd& a, const Surd& b) { return a + (-b); }

Surd operator*(const Surd& x, const Surd& y) {
    // Basis element i is √2^(i&1)·√3^(i>>1), so e_i·e_j = e_(i^j)·f(i&j) with the squares that
    // the two share: f = 1, 2, 3, 6 for i&j = 0, 1, 2, 3. Only non-zero pairs are multiplied:
    // entries of rotation matrices have one or two non-zero coefficients, not four.
    static constexpr std::array<std::int64_t, 4> kShared = {1, 2, 3, 6};
    Surd out;
    for (int i = 0; i < 4; ++i) {
        const Rational& a = x.c_[static_cast<std::size_t>(i)];
        if (a.is_zero()) continue;
        for (int j = 0; j < 4; ++j) {
            const Rational& b = y.c_[static_cast<std::size_t>(j)];
            if (b.is_zero()) continue;
            Rational term = a * b;
            if (const std::int64_t f = kShared[static_cast<std::size_t>(i & j)]; f != 1)
                term = term * Rational(f);
            auto& c = out.c_[static_cast<std::size_t>(i ^ j)];
            c = c + term;
        }
    }
    // An inexact operand stays inexact even where its other coefficients are zero.
    if (!x.exact() || !y.exact()) out.c_[0] = Rational::inexact();
    return out;
}

Surd cos_15_multiple(long long k) {
    long long r = k % 24;
    if (r < 0) r += 24;
    // cos over 0..90° in 15° steps; the other quadrants by symmetry.
    auto first_quadrant = [](long long q) -> Surd {
        switch (q) {
            case 0:
                return Surd(1);
            case 1:
                return Surd(0, Rational::fraction(1, 4), 0, Rational::fraction(1, 4));
            case 2:
                return Surd::times_sqrt(Rational::fraction(1, 2), 3);
            case 3:
                return Surd::times_sqrt(Rational::fraction(1, 2), 2);
            case 4:
                return Surd(Rational::fraction(1, 2));
            case 5:
                return Surd(0, Rational::fraction(-1, 4), 0, Rational::fraction(1, 4));
            default:
                return Surd(0);
        }
    };
    if (r <= 6) return first_quadrant(r);
    if (r <= 12) return -first_quadrant(12 - r);
    if (r <= 18) return -first_quadrant(r - 12);
    return first_quadrant(24 - r);
}

Surd sin_15_multiple(long long k) { return cos_15_multiple(k - 6); }

std::optional<Surd> inverse(const Surd& x) {
    if (!x.exact() || x.is_zero()) return std::nullopt;
    const Surd s2(x.coef(0), -x.coef(1), x.coef(2), -x.coef(3));
    const Surd y = x * s2;  // p + q·√3
    const Surd s3(y.coef(0), 0, -y.coef(2), 0);
    const Surd z = y * s3;  // rational
    if (!z.exact() || z.is_zero()) return std::nullopt;
    const Surd out = s2 * s3 * Surd(Rational(1) / z.coef(0));
    if (!out.exact()) return std::nullopt;
    return out;
}

std::optional<Surd> inverse_sqrt(const Rational& r) {
    if (!r.exact() || r.num() <= 0) return std::nullopt;
    // 1/√(n/d) = √(n·d)/n, and n·d = m²·k with k square-free in {1, 2, 3, 6}.
    std::int64_t nd = 0;
    if (!mul(r.num(), r.den(), nd)) return std::nullopt;
    for (int k : Surd::kRadicands) {
        if (nd % k != 0) continue;
        const std::int64_t q = nd / k;
        const std::int64_t m = isqrt(q);
        if (m * m != q) continue;
        const Rational coef = Rational::fraction(m, r.num());
        if (!coef.exact()) return std::nullopt;
        return Surd::times_sqrt(coef, k);
    }
    return std::nullopt;
}

// ---- Text ----------------------------------------------------------------------------------

namespace {

void append_int(std::string& out, std::int64_t v) {
    char buf[24];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}

/// Appends |coef|·√k = (p/q)·√k in Python syntax (p > 0): "3", "3/4", "sqrt(2)", "3*sqrt(2)",
/// "sqrt(2)/4", "(3*sqrt(2))/4".
void python_term(std::string& out, std::int64_t p, std::int64_t q, int k) {
    if (k == 1) {
        append_int(out, p);
    } else {
        const bool parens = q != 1 && p != 1;
        if (parens) out += '(';
        if (p != 1) {
            append_int(out, p);
            out += '*';
        }
        out += "sqrt(";
        append_int(out, k);
        out += ')';
        if (parens) out += ')';
    }
    if (q != 1) {
        out += '/';
        append_int(out, q);
    }
}

/// Appends the same in LaTeX: "3", "\frac{3}{4}", "\sqrt{2}", "3\sqrt{2}", "\frac{\sqrt{2}}{4}".
void latex_term(std::string& out, std::int64_t p, std::int64_t q, int k) {
    if (q != 1) out += "\\frac{";
    if (k == 1 || p != 1) append_int(out, p);
    if (k != 1) {
        out += "\\sqrt{";
        append_int(out, k);
        out += '}';
    }
    if (q != 1) {
        out += "}{";
        append_int(out, q);
        out += '}';
    }
}

template <class Term>
void join_terms(std::string& out, const Surd& x, Term term) {
    const std::size_t start = out.size();
    for (int i = 0; i < 4; ++i) {
        const Rational& c = x.coef(i);
        if (c.is_zero()) continue;
        const bool negative = c.num() < 0;
        if (out.size() == start) {
            if (negative) out += '-';
        } else {
            out += negative ? " - " : " + ";
        }
        term(out, negative ? -c.num() : c.num(), c.den(),
             Surd::kRadicands[static_cast<std::size_t>(i)]);
    }
    if (out.size() == start) out += '0';
}

}  // namespace

void append_python(std::string& out, const Surd& x) { join_terms(out, x, python_term); }
void append_latex(std::string& out, const Surd& x) { join_terms(out, x, latex_term); }

std::string to_python(const Surd& x) {
    std::string out;
    append_python(out, x);
    return out;
}

std::string to_latex(const Surd& x) {
    std::string out;
    append_latex(out, x);
    return out;
}

}  // namespace shadelab::core
