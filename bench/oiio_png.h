#pragma once
/// \file
/// The PNG encoder api::encode_png replaced (OpenImageIO's writer: libpng and zlib), kept in the
/// benchmarks as the peer of the current one (defined in png_bench.cpp).

#include <vector>

#include "api/png_codec.h"
#include "core/image/image.h"

namespace shadelab::bench {

/// PNG bytes of `image` through OpenImageIO's PNG writer in memory: zlib at `level` (0..9), one
/// libpng filter bit (`png_filter_bit`, PNG_FILTER_NONE = 0x08 ...) for every row.
std::vector<unsigned char> encode_png_oiio(const core::Image8& image, int level, int png_filter_bit);

/// libpng's PNG_FILTER_* bit of a PNG filter type.
int libpng_filter_bit(api::PngFilter filter);

}  // namespace shadelab::bench
