#pragma once
/// \file
/// Exact numbers for the answers to rotation problems: rationals with 64-bit numerator and
/// denominator, and the field Q(√2, √3) = { a + b·√2 + c·√3 + d·√6 : a, b, c, d rational }.
///
/// Teaching note. sin and cos of every multiple of 15° lie in Q(√2, √3) (cos 15° = (√6 + √2)/4,
/// cos 30° = √3/2, cos 45° = √2/2, ...), and so does 1/|v| for an axis v whose squared length is
/// a rational square times 1, 2, 3 or 6 ((0, 3, 4): 5; (0, 5, 5): 5√2; (1, 1, 1): √3). The field is
/// closed under +, −, ·, so every matrix built from such steps, and the image of a rational point,
/// can be written exactly. The basis products are √2·√2 = 2, √3·√3 = 3, √2·√3 = √6, √2·√6 = 2√3,
/// √3·√6 = 3√2, √6·√6 = 6.
///
/// Overflow. The rationals are int64/int64, reduced by gcd; every product and sum is checked
/// (__builtin_*_overflow). A result that does not fit is not an error: the value is marked
/// *inexact* and the exact form of whatever it feeds is simply unavailable (the api then writes
/// `null` for it, and the double results still come). Every operation on an inexact value gives
/// an inexact value.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace shadelab::core {

/// A reduced fraction num/den with den > 0, or the "inexact" marker after an overflow.
class Rational {
  public:
    /// Zero.
    constexpr Rational() = default;
    /// The integer n.
    constexpr Rational(std::int64_t n)  // NOLINT: implicit from integers is natural
        : num_(n == std::numeric_limits<std::int64_t>::min() ? 0 : n),
          den_(n == std::numeric_limits<std::int64_t>::min() ? 0 : 1) {}
    /// num/den reduced; den == 0 or a value that does not fit gives the inexact marker.
    static Rational fraction(std::int64_t num, std::int64_t den);
    /// The exact value of the *shortest decimal* that reads back as `x` (so 0.1 -> 1/10, as the
    /// user wrote it in JSON); inexact when it does not fit (|x| ≥ 1e18, or too many digits).
    static Rational from_double(double x);
    /// The inexact marker.
    static Rational inexact();

    [[nodiscard]] bool exact() const noexcept { return den_ != 0; }
    [[nodiscard]] std::int64_t num() const noexcept { return num_; }
    [[nodiscard]] std::int64_t den() const noexcept { return den_; }
    [[nodiscard]] bool is_zero() const noexcept { return exact() && num_ == 0; }
    [[nodiscard]] double to_double() const noexcept;

    friend Rational operator+(const Rational& a, const Rational& b);
    friend Rational operator-(const Rational& a, const Rational& b);
    friend Rational operator*(const Rational& a, const Rational& b);
    friend Rational operator-(const Rational& a);
    /// a / b; division by zero gives the inexact marker.
    friend Rational operator/(const Rational& a, const Rational& b);
    friend bool operator==(const Rational&, const Rational&) = default;

  private:
    std::int64_t num_ = 0;
    std::int64_t den_ = 1;  ///< 0 marks inexact
};

/// An element a + b·√2 + c·√3 + d·√6 of Q(√2, √3), or inexact if any coefficient is.
class Surd {
  public:
    /// The basis: 1, √2, √3, √6 (index 0..3).
    static constexpr std::array<int, 4> kRadicands = {1, 2, 3, 6};

    constexpr Surd() = default;
    Surd(Rational r) : c_{r, 0, 0, 0} {}                // NOLINT: a rational is an element
    Surd(std::int64_t n) : c_{Rational(n), 0, 0, 0} {}  // NOLINT
    /// a + b√2 + c√3 + d√6.
    Surd(Rational a, Rational b, Rational c, Rational d) : c_{a, b, c, d} {}
    /// r·√k for k in {1, 2, 3, 6}.
    static Surd times_sqrt(Rational r, int k);

    [[nodiscard]] bool exact() const noexcept;
    /// Coefficient of the basis element kRadicands[i].
    [[nodiscard]] const Rational& coef(int i) const { return c_[static_cast<std::size_t>(i)]; }
    [[nodiscard]] bool is_zero() const noexcept;
    /// The value in double (within a few ulps of the coefficients' values).
    [[nodiscard]] double to_double() const noexcept;

    friend Surd operator+(const Surd& a, const Surd& b);
    friend Surd operator-(const Surd& a, const Surd& b);
    friend Surd operator-(const Surd& a);
    friend Surd operator*(const Surd& a, const Surd& b);
    friend bool operator==(const Surd&, const Surd&) = default;

  private:
    std::array<Rational, 4> c_{};
};

/// 1/x in the field (through the conjugates x → σ₂(x) flipping √2 and σ₃ flipping √3: x·σ₂(x) is
/// p + q√3, and (p + q√3)(p − q√3) = p² − 3q² is rational); nullopt for 0, an inexact x, or on
/// overflow.
std::optional<Surd> inverse(const Surd& x);

/// cos(k·15°) exactly.
Surd cos_15_multiple(long long k);
/// sin(k·15°) exactly.
Surd sin_15_multiple(long long k);

/// 1/√r for a rational r > 0 whose square-free part is 1, 2, 3 or 6 (r = q²·k), as an element
/// of the field; nullopt otherwise (1/√14 is not in Q(√2, √3)) or on overflow.
std::optional<Surd> inverse_sqrt(const Rational& r);

/// The value as Python/SymPy reads it: "0", "17/25", "-sqrt(3)/2", "(2*sqrt(3))/5",
/// "5 + (5*sqrt(3))/2", "sqrt(6)/4 + sqrt(2)/4". Precondition: exact().
std::string to_python(const Surd& x);
/// The value in LaTeX: "\frac{\sqrt{3}}{2}", "5 + \frac{5\sqrt{3}}{2}". Precondition: exact().
std::string to_latex(const Surd& x);
/// to_python and to_latex appended to `out` (no string of their own: answers write ~160 of them).
void append_python(std::string& out, const Surd& x);
void append_latex(std::string& out, const Surd& x);

}  // namespace shadelab::core
