#pragma once
/// \file
/// PNG encoding and decoding in memory. Encoding writes the chunks (IHDR, one IDAT, IEND) itself
/// over libdeflate; decoding goes through OpenImageIO (an IOMemReader proxy, no temporary files)
/// and reads the header first and checks the dimensions against the
/// limits before a pixel is decoded (decompression bombs).

#include <cstdint>
#include <expected>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "api/limits.h"
#include "api/problem.h"
#include "core/common/executor.h"
#include "core/image/image.h"

namespace shadelab::api {

/// The PNG row filter applied to every row (PNG specification, section 9.2). For libdeflate's
/// levels shadelab's own images compress best unfiltered for the time spent, for level 1's run
/// coder Up-filtered (bench/README.md); the others are here for the benchmark's sweep.
enum class PngFilter : std::uint8_t { kNone = 0, kSub = 1, kUp = 2, kAverage = 3, kPaeth = 4 };

/// How hard to compress. The encoder writes the PNG chunks itself. Level 1 (the default) is its
/// own fast coder (png_run_deflate.h): the rows Up-filtered, cut into bands of about 256 KB that
/// are coded at once on the executor's workers (literals and runs, one Huffman block a band) and
/// joined into one zlib stream. Levels 0 and 2..9 deflate the rows in one call of libdeflate
/// (a whole-buffer DEFLATE) at that level: 0 stores the rows, 9 gives the smallest files of the
/// API's range (libdeflate's own scale goes on to 12), unfiltered. `smallest()` is level 9.
struct PngOptions {
    int compression_level = 1;  ///< 0..9 (1: the band coder; others libdeflate's scale)
    /// The row filter; absent: the level's own (Up for level 1, none for the others).
    std::optional<PngFilter> filter = std::nullopt;

    /// The option for smaller files: level 9, unfiltered.
    static constexpr PngOptions smallest() noexcept { return PngOptions{9, PngFilter::kNone}; }
};

/// The identity of the PNG encoder's output (the library and how it is driven). It enters image
/// ETags beside the renderer version: a strong ETag promises the same bytes, and the same pixels
/// give other bytes when this changes.
std::string_view png_encoder_version();

/// Encodes `image` (8-bit RGB) as PNG bytes. Deterministic: same pixels and options, same bytes,
/// whatever the executor (level 1's bands run on its workers; none: on the calling thread).
std::vector<std::uint8_t> encode_png(const core::Image8& image, const PngOptions& options = {},
                                     core::Executor* executor = nullptr);

/// The leading bytes of a PNG that hold its size: the signature and the IHDR chunk's fields.
inline constexpr std::size_t kPngHeaderBytes = 33;

/// A PNG's size as its header (IHDR) gives it.
struct PngSize {
    int width = 0;
    int height = 0;
};

/// Reads a PNG's size from its first kPngHeaderBytes bytes, without decoding anything: 422 when
/// they are not a PNG's signature and IHDR, 413 when the size exceeds `limits` (the same checks
/// and messages decode_png makes first).
std::expected<PngSize, Problem> check_png_header(std::span<const std::uint8_t> bytes,
                                                 const Limits& limits, const std::string& pointer);

/// A PNG sent as base64 text, checked the way a request is validated on the I/O thread: the
/// whole text must be valid base64 (one pass, nothing allocated by its size) and the header's
/// size within `limits`; only the first kPngHeaderBytes bytes are decoded, and no pixel is.
/// What only the full decode can tell (a file cut short, a corrupt stream) is left to
/// decode_png_base64, in the task that runs.
std::expected<PngSize, Problem> check_png_base64(std::string_view text, const Limits& limits,
                                                 const std::string& pointer);
/// base64_decode, then decode_png; the same 422 for bad base64 as check_png_base64.
std::expected<core::Image8, Problem> decode_png_base64(std::string_view text, const Limits& limits,
                                                       const std::string& pointer);

/// How many times decode_png ran in this process (a counter for tests: a request's preparation
/// must not decode an image).
std::uint64_t png_decodes() noexcept;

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
