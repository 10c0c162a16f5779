#include "core/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace shadelab::core {

Image8::Image8(int w, int h, Rgb8 fill) : width(w), height(h) {
    rgb.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
    for (std::size_t i = 0; i < rgb.size(); i += 3) {
        rgb[i] = fill[0];
        rgb[i + 1] = fill[1];
        rgb[i + 2] = fill[2];
    }
}

void Image8::fill_span(int y, int x0, int x1, Rgb8 c) noexcept {
    std::uint8_t* p = rgb.data() + index(x0, y);
    auto n = static_cast<std::size_t>(x1 - x0) * 3;
    // Spans are the fills' hot loop: copy a 96-byte (32-pixel) pattern in blocks, which the
    // compiler turns into wide stores, instead of writing 3 bytes at a time.
    constexpr std::size_t kBlock = 96;
    if (n >= kBlock) {
        std::uint8_t pattern[kBlock];
        for (std::size_t i = 0; i < kBlock; i += 3) {
            pattern[i] = c[0];
            pattern[i + 1] = c[1];
            pattern[i + 2] = c[2];
        }
        for (; n >= kBlock; n -= kBlock, p += kBlock) std::memcpy(p, pattern, kBlock);
    }
    for (; n > 0; n -= 3, p += 3) {
        p[0] = c[0];
        p[1] = c[1];
        p[2] = c[2];
    }
}

std::uint8_t quantize(double v, double gamma) noexcept {
    if (!(v > 0.0)) return 0;  // also maps NaN to 0
    if (v >= 1.0) return 255;
    if (gamma != 1.0) v = std::pow(v, 1.0 / gamma);
    return static_cast<std::uint8_t>(std::floor(255.0 * v + 0.5));
}

}  // namespace shadelab::core
