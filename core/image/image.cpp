#include "core/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace shadelab::core {

Image8::Image8(int w, int h, Rgb8 fill) : width(w), height(h) {
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3;
    // A grey (black, white) fill is one byte value: the vector's own fill. Otherwise the first
    // pixel, then the filled prefix copied onto what follows it, doubling each time.
    if (fill[0] == fill[1] && fill[1] == fill[2]) {
        rgb.assign(n, fill[0]);
        return;
    }
    rgb.resize(n);
    if (n == 0) return;
    std::memcpy(rgb.data(), fill.data(), 3);
    for (std::size_t done = 3; done < n;) {
        const std::size_t step = std::min(done, n - done);
        std::memcpy(rgb.data() + done, rgb.data(), step);
        done += step;
    }
}

namespace detail {

/// Long spans: a prefix of 64 pixels in the short spans' word stores, then the painted prefix
/// doubled with memcpy (OpenCV's hline does the same) until the span is full. On the 4096²
/// star this was faster than a loop of 16-byte or 32-byte stores of a prepared pattern
/// (bench/README.md); the prefix in words, not bytes, is what changed.
void fill_rgb_wide(std::uint8_t* p, std::size_t n, Rgb8 c) noexcept {
    constexpr std::size_t kPrefix = 2 * kShortRgbSpan * 3;
    Image8::fill_rgb(p, kShortRgbSpan, c);
    Image8::fill_rgb(p + kShortRgbSpan * 3, n < kPrefix ? n / 3 - kShortRgbSpan : kShortRgbSpan,
                     c);
    for (std::size_t done = kPrefix; done < n;) {
        const std::size_t chunk = done < n - done ? done : n - done;
        std::memcpy(p + done, p, chunk);
        done += chunk;
    }
}

}  // namespace detail

std::uint8_t quantize(double v, double gamma) noexcept {
    if (!(v > 0.0)) return 0;  // also maps NaN to 0
    if (v >= 1.0) return 255;
    if (gamma != 1.0) v = std::pow(v, 1.0 / gamma);
    return static_cast<std::uint8_t>(std::floor(255.0 * v + 0.5));
}

}  // namespace shadelab::core
