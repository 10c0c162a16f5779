#include "core/raster/region_mask.h"

namespace shadelab::core {

RegionMask::RegionMask(int w, int h, std::uint8_t state)
    : width(w),
      height(h),
      cells(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), state) {}

RegionMask boundary_region(const Image8& image, Rgb8 boundary) {
    RegionMask mask(image.width, image.height, RegionMask::kBlocked);
    const std::uint8_t* p = image.rgb.data();
    for (std::size_t i = 0; i < mask.cells.size(); ++i, p += 3) {
        const bool is_boundary = p[0] == boundary[0] && p[1] == boundary[1] && p[2] == boundary[2];
        mask.cells[i] = is_boundary ? RegionMask::kBlocked : RegionMask::kOpen;
    }
    return mask;
}

RegionMask interior_region(const Image8& image, glm::ivec2 seed) {
    const Rgb8 c = image.at(seed.x, seed.y);
    RegionMask mask(image.width, image.height, RegionMask::kBlocked);
    const std::uint8_t* p = image.rgb.data();
    for (std::size_t i = 0; i < mask.cells.size(); ++i, p += 3) {
        const bool same = p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
        mask.cells[i] = same ? RegionMask::kOpen : RegionMask::kBlocked;
    }
    return mask;
}

void paint_filled(const RegionMask& mask, Rgb8 color, Image8& image) {
    std::uint8_t* p = image.rgb.data();
    for (std::size_t i = 0; i < mask.cells.size(); ++i, p += 3) {
        if (mask.cells[i] != RegionMask::kFilled) continue;
        p[0] = color[0];
        p[1] = color[1];
        p[2] = color[2];
    }
}

}  // namespace shadelab::core
