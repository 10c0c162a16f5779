#pragma once
/// \file
/// The raster a seed fill works on: one byte per pixel saying whether the fill may enter it.
/// Building the mask is where "boundary" and "interior" regions differ (the v1 API); the fills
/// themselves only see open and blocked pixels, which lets the renderer reuse them on a mask of
/// a face's outline.

#include <cstdint>
#include <glm/vec2.hpp>
#include <vector>

#include "core/image/image.h"

namespace shadelab::core {

/// Per-pixel state of a seed fill, row-major, width * height bytes.
struct RegionMask {
    static constexpr std::uint8_t kBlocked = 0;  ///< boundary: never entered
    static constexpr std::uint8_t kOpen = 1;     ///< may be filled, not yet
    static constexpr std::uint8_t kFilled = 2;   ///< repainted by the fill

    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> cells;

    RegionMask() = default;
    /// A width x height mask with every cell `state`. Size checked by the caller.
    RegionMask(int w, int h, std::uint8_t state = kOpen);

    [[nodiscard]] bool contains(int x, int y) const noexcept {
        return x >= 0 && y >= 0 && x < width && y < height;
    }
    [[nodiscard]] std::size_t index(int x, int y) const noexcept {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(x);
    }
    [[nodiscard]] std::uint8_t at(int x, int y) const noexcept { return cells[index(x, y)]; }
    void set(int x, int y, std::uint8_t s) noexcept { cells[index(x, y)] = s; }
};

/// `region: "boundary"`: open wherever the colour is not `boundary`.
RegionMask boundary_region(const Image8& image, Rgb8 boundary);
/// `region: "interior"`: open exactly where the colour equals the seed pixel's. Precondition:
/// the seed is on the image.
RegionMask interior_region(const Image8& image, glm::ivec2 seed);
/// Paints `color` on every kFilled pixel of `mask` (same size as `image`).
void paint_filled(const RegionMask& mask, Rgb8 color, Image8& image);

}  // namespace shadelab::core
