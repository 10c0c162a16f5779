#pragma once
/// \file
/// Raster images owned by value. `Image8` is 8-bit RGB, row-major, top row first, the layout
/// PNG encoding and the fills work on. Pixel (x, y) covers [x, x+1) x [y, y+1).

#include <array>
#include <cstddef>
#include <cstdint>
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
    void fill_span(int y, int x0, int x1, Rgb8 c) noexcept;
};

/// Quantizes a linear intensity in [0, 1] (clamped) to a byte as the v1 API says:
/// round_half_up(255 * clamp(v, 0, 1)^(1/gamma)).
std::uint8_t quantize(double v, double gamma = 1.0) noexcept;

}  // namespace shadelab::core
