#pragma once
/// \file
/// Raster images owned by value. `Image8` is 8-bit RGB, row-major, top row first, the layout
/// PNG encoding and the fills work on. Pixel (x, y) covers [x, x+1) x [y, y+1).

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace shadelab::core {

/// An 8-bit RGB colour.
using Rgb8 = std::array<std::uint8_t, 3>;

/// 8-bit RGB image, 3 bytes per pixel, no padding between rows.
struct Image8 {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes

    Image8() = default;
    /// A width x height image filled with `fill`. Preconditions: width, height >= 0 and the size
    /// already checked against the caller's limits (api does that for untrusted input).
    Image8(int w, int h, Rgb8 fill = {0, 0, 0});

    [[nodiscard]] bool contains(int x, int y) const noexcept {
        return x >= 0 && y >= 0 && x < width && y < height;
    }
    [[nodiscard]] std::size_t index(int x, int y) const noexcept {
        return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(x)) * 3;
    }
    [[nodiscard]] Rgb8 at(int x, int y) const noexcept {
        const std::size_t i = index(x, y);
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
    void set(int x, int y, Rgb8 c) noexcept {
        const std::size_t i = index(x, y);
        rgb[i] = c[0];
        rgb[i + 1] = c[1];
        rgb[i + 2] = c[2];
    }
    /// Sets pixels [x0, x1) of row y to c. Preconditions: 0 <= x0 <= x1 <= width, row in range.
    /// Fills send spans row after row (SpanSink's order), so the start of the span two rows
    /// down is requested for writing now: a small polygon's next rows are each in another page
    /// of a large image, and waiting for each in turn was a large part of its time.
    void fill_span(int y, int x0, int x1, Rgb8 c) noexcept {
        if (y + 2 < height) __builtin_prefetch(rgb.data() + index(x0, y + 2), 1);
        fill_rgb(rgb.data() + index(x0, y), static_cast<std::size_t>(x1 - x0), c);
    }
    /// Sets `count` pixels from p on to c (the span write of the fills).
    static void fill_rgb(std::uint8_t* p, std::size_t count, Rgb8 c) noexcept;
};

namespace detail {
/// The 3-byte pattern of c repeated, read from byte `phase` (0, 1 or 2) on, as 8 bytes.
inline std::uint64_t rgb_word(Rgb8 c, int phase) noexcept {
    std::uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = c[static_cast<std::size_t>((phase + i) % 3)];
    std::uint64_t w;
    std::memcpy(&w, b, 8);
    return w;
}
/// Spans of more pixels than this go the wide way (16-byte stores of a prepared pattern).
inline constexpr std::size_t kShortRgbSpan = 32;
void fill_rgb_wide(std::uint8_t* p, std::size_t n, Rgb8 c) noexcept;
}  // namespace detail

/// Short spans (the fills' usual case: a small polygon's rows) in 8-byte stores of the colour's
/// pattern: a word at byte k of the span starts at phase k mod 3 of the pattern (8 ≡ 2 mod 3),
/// and the last word, at n − 8 with n a multiple of 3, always at phase 1; the words may overlap,
/// they write the same bytes. Longer spans: detail::fill_rgb_wide.
inline void Image8::fill_rgb(std::uint8_t* p, std::size_t count, Rgb8 c) noexcept {
    const std::size_t n = count * 3;
    if (n < 8) {
        for (std::size_t i = 0; i < n; i += 3) {
            p[i] = c[0];
            p[i + 1] = c[1];
            p[i + 2] = c[2];
        }
        return;
    }
    if (count > detail::kShortRgbSpan) {
        detail::fill_rgb_wide(p, n, c);
        return;
    }
    const std::uint64_t w0 = detail::rgb_word(c, 0), w1 = detail::rgb_word(c, 1),
                        w2 = detail::rgb_word(c, 2);
    std::size_t k = 0;
    for (; k + 24 <= n; k += 24) {
        std::memcpy(p + k, &w0, 8);
        std::memcpy(p + k + 8, &w2, 8);
        std::memcpy(p + k + 16, &w1, 8);
    }
    if (k + 8 <= n) std::memcpy(p + k, &w0, 8);
    if (k + 16 <= n) std::memcpy(p + k + 8, &w2, 8);
    std::memcpy(p + n - 8, &w1, 8);
}

/// Quantizes a linear intensity in [0, 1] (clamped) to a byte as the v1 API says:
/// round_half_up(255 * clamp(v, 0, 1)^(1/gamma)).
std::uint8_t quantize(double v, double gamma = 1.0) noexcept;

}  // namespace shadelab::core
