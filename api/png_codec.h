#pragma once
/// \file
/// PNG encoding and decoding in memory through OpenImageIO (IOVecOutput / IOMemReader proxies,
/// no temporary files). Decoding reads the header first and checks the dimensions against the
/// limits before a pixel is decoded (decompression bombs).

#include <cstdint>
#include <expected>
#include <span>
#include <string>
#include <vector>

#include "api/limits.h"
#include "api/problem.h"
#include "core/image/image.h"

namespace shadelab::api {

/// libpng's PNG_FILTER_NONE bit (png.h): every row stored unfiltered.
inline constexpr int kPngFilterNone = 0x08;

/// How hard to compress. The default is the fast setting measured in bench/README.md (1024 x 1024
/// in about 4-8 ms of CPU: zlib level 1, no row filter; libpng's adaptive filter choice costs 3-4x
/// more and gives files about as large); `smallest()` is level 9, still unfiltered (about 3x the
/// time of the default for files 2-3x smaller; adaptive filtering at level 9 took up to 60x).
struct PngOptions {
    int compression_level = 1;  ///< zlib level 0..9
    /// libpng filter selection: PNG_FILTER_* bit mask; 0 lets libpng choose (adaptive).
    int filter = kPngFilterNone;

    /// The option for smaller files: zlib level 9, unfiltered.
    static constexpr PngOptions smallest() noexcept { return PngOptions{9, kPngFilterNone}; }
};

/// Encodes `image` (8-bit RGB) as PNG bytes. Deterministic: same pixels, same bytes.
std::vector<std::uint8_t> encode_png(const core::Image8& image, const PngOptions& options = {});

/// Decodes PNG bytes to 8-bit RGB (alpha dropped, grey expanded, 16-bit reduced to 8).
/// 422 when the bytes are not a PNG; 413 when its header's dimensions exceed `limits`.
/// `pointer` names the request field in errors.
std::expected<core::Image8, Problem> decode_png(std::span<const std::uint8_t> bytes,
                                                const Limits& limits, const std::string& pointer);

/// Base64 (RFC 4648, standard alphabet, padded).
std::string base64_encode(std::span<const std::uint8_t> bytes);
/// Strict base64 decoding; white space is skipped. nullopt on any other character.
std::optional<std::vector<std::uint8_t>> base64_decode(std::string_view text);

}  // namespace shadelab::api
