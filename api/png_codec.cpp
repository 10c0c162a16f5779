#include "api/png_codec.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <limits>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <optional>
#include <stdexcept>

#include <libdeflate.h>
#include <zlib.h>

#include "api/png_run_deflate.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace shadelab::api {

namespace OIIO = OIIO_NAMESPACE;

namespace {

// ---- Encoding ---------------------------------------------------------------------------------
// A PNG is the 8-byte signature and a list of chunks (length, type, data, CRC-32 of type and
// data). An 8-bit RGB image needs three: IHDR (size and pixel format), IDAT (the zlib stream of
// the filtered rows: each row is a filter-type byte and the row's bytes) and IEND.

void put32(std::uint8_t* p, std::uint32_t v) {
    p[0] = static_cast<std::uint8_t>(v >> 24);
    p[1] = static_cast<std::uint8_t>(v >> 16);
    p[2] = static_cast<std::uint8_t>(v >> 8);
    p[3] = static_cast<std::uint8_t>(v);
}

/// Writes a chunk's length and type before `data_size` bytes already at `p + 8`, and its CRC
/// after them. Returns the end of the chunk.
std::uint8_t* finish_chunk(std::uint8_t* p, const char (&type)[5], std::size_t data_size) {
    put32(p, static_cast<std::uint32_t>(data_size));
    std::memcpy(p + 4, type, 4);
    put32(p + 8 + data_size,
          static_cast<std::uint32_t>(libdeflate_crc32(0, p + 4, data_size + 4)));
    return p + 12 + data_size;
}

/// Paeth's predictor (PNG specification, 9.4): the neighbour nearest to a + b - c.
std::uint8_t paeth(int a, int b, int c) {
    const int p = a + b - c;
    const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    if (pa <= pb && pa <= pc) return static_cast<std::uint8_t>(a);
    return static_cast<std::uint8_t>(pb <= pc ? b : c);
}

/// Row `y` of `image` filtered with `filter` into `out` (filter byte first).
void filter_row(const core::Image8& image, int y, PngFilter filter, std::uint8_t* __restrict out) {
    constexpr std::size_t bpp = 3;
    const std::size_t n = std::size_t(image.width) * bpp;
    const std::uint8_t* __restrict row = image.rgb.data() + std::size_t(y) * n;
    const std::uint8_t* __restrict up = y > 0 ? row - n : nullptr;  // the previous row (none: zeros)
    *out++ = static_cast<std::uint8_t>(filter);
    switch (filter) {
    case PngFilter::kNone:
        std::memcpy(out, row, n);
        return;
    case PngFilter::kSub:
        for (std::size_t i = 0; i < std::min(bpp, n); ++i) out[i] = row[i];
        for (std::size_t i = bpp; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - row[i - bpp]);
        return;
    case PngFilter::kUp:
        if (up == nullptr) {
            std::memcpy(out, row, n);
            return;
        }
        for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(row[i] - up[i]);
        return;
    case PngFilter::kAverage:
        for (std::size_t i = 0; i < n; ++i) {
            const int a = i >= bpp ? row[i - bpp] : 0, b = up ? up[i] : 0;
            out[i] = static_cast<std::uint8_t>(row[i] - (a + b) / 2);
        }
        return;
    case PngFilter::kPaeth:
        for (std::size_t i = 0; i < n; ++i) {
            const int a = i >= bpp ? row[i - bpp] : 0, b = up ? up[i] : 0;
            const int c = up && i >= bpp ? up[i - bpp] : 0;
            out[i] = static_cast<std::uint8_t>(row[i] - paeth(a, b, c));
        }
        return;
    }
}

struct CompressorDeleter {
    void operator()(libdeflate_compressor* c) const noexcept { libdeflate_free_compressor(c); }
};
using Compressor = std::unique_ptr<libdeflate_compressor, CompressorDeleter>;

/// A compressor of `level`, kept per thread (a level-1 compressor is about 0.5 MB of tables,
/// level 9 more; allocating one per image would cost as much as compressing a small one). Its
/// state is reset by every call, so the output depends on the input and the level only.
libdeflate_compressor* compressor_for(int level) {
    thread_local std::array<Compressor, 13> by_level;
    auto& slot = by_level[static_cast<std::size_t>(level)];
    if (!slot) slot.reset(libdeflate_alloc_compressor(level));
    return slot.get();
}

/// Images up to this size (filtered rows and the compressed bound together) are encoded in a
/// per-thread scratch buffer that is kept: mapping and faulting in 6 MB afresh for every 1024^2
/// image costs about a third of the compression. Larger ones get a buffer of their own.
constexpr std::size_t kKeptScratch = std::size_t(16) << 20;

std::uint8_t* kept_scratch(std::size_t size) {
    thread_local std::unique_ptr<std::uint8_t[]> buffer;
    thread_local std::size_t capacity = 0;
    if (size > capacity) {
        buffer.reset(new std::uint8_t[size]);
        capacity = size;
    }
    return buffer.get();
}

/// Signature, IHDR, one IDAT of `packed` zlib bytes written by `fill(idat_data)`, IEND.
template <class Fill>
std::vector<std::uint8_t> png_file(const core::Image8& image, std::size_t packed, Fill&& fill) {
    static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    std::vector<std::uint8_t> png(8 + (12 + 13) + (12 + packed) + 12);
    std::uint8_t* p = png.data();
    std::memcpy(p, kSignature, 8);
    p += 8;
    put32(p + 8, static_cast<std::uint32_t>(image.width));
    put32(p + 12, static_cast<std::uint32_t>(image.height));
    p[16] = 8;  // bit depth
    p[17] = 2;  // colour type: RGB
    p[18] = 0;  // compression method: deflate
    p[19] = 0;  // filter method 0: the five filter types
    p[20] = 0;  // not interlaced
    p = finish_chunk(p, "IHDR", 13);
    fill(p + 8);
    p = finish_chunk(p, "IDAT", packed);
    finish_chunk(p, "IEND", 0);
    return png;
}

/// Level 1: the rows in bands of about this many bytes, each coded by deflate_band_runs (a
/// fixed size, so the bytes do not depend on how many workers there are).
constexpr std::size_t kBandBytes = std::size_t(256) << 10;

std::vector<std::uint8_t> encode_bands(const core::Image8& image, PngFilter filter,
                                       core::Executor* executor) {
    const std::size_t row_bytes = 1 + std::size_t(image.width) * 3;
    const std::size_t rows_per_band = std::max<std::size_t>(1, kBandBytes / row_bytes);
    const std::size_t height = static_cast<std::size_t>(image.height);
    const std::size_t bands = (height + rows_per_band - 1) / rows_per_band;
    struct Band {
        std::vector<std::uint8_t> out;  // the band's DEFLATE blocks
        std::uint32_t adler = 1;        // Adler-32 of its filtered rows
    };
    std::vector<Band> band(bands);
    auto code = [&](std::size_t b, std::size_t) {
        // The filtered rows, runs and blocks in buffers kept by the thread (uninitialized,
        // reused image to image: fresh ones cost page faults and zeroing comparable to the coding).
        thread_local std::unique_ptr<std::uint8_t[]> raw, out;
        thread_local std::unique_ptr<std::uint32_t[]> runs;
        thread_local std::size_t raw_capacity = 0, out_capacity = 0;
        const std::size_t y0 = b * rows_per_band, y1 = std::min(height, y0 + rows_per_band);
        const std::size_t size = (y1 - y0) * row_bytes;
        const std::size_t bound = deflate_band_bound(size);
        if (size > raw_capacity) {
            raw = std::make_unique_for_overwrite<std::uint8_t[]>(size);
            runs = std::make_unique_for_overwrite<std::uint32_t[]>(size / 2 + 2);
            raw_capacity = size;
        }
        if (bound > out_capacity) {
            out = std::make_unique_for_overwrite<std::uint8_t[]>(bound);
            out_capacity = bound;
        }
        for (std::size_t y = y0; y < y1; ++y)
            filter_row(image, static_cast<int>(y), filter, raw.get() + (y - y0) * row_bytes);
        const std::size_t n = deflate_band_runs(raw.get(), size, b + 1 == bands, out.get(), runs.get());
        band[b].out.assign(out.get(), out.get() + n);
        band[b].adler = static_cast<std::uint32_t>(libdeflate_adler32(1, raw.get(), size));
    };
    core::InlineExecutor inline_executor;
    (executor != nullptr ? *executor : inline_executor).parallel_for(bands, code);

    // The zlib stream (RFC 1950): header 78 01 (32 KB window, fastest), the bands, Adler-32.
    // Adler-32 of the whole from the bands' (zlib's adler32_combine).
    std::size_t packed = 2 + 4;
    uLong adler = 1;
    for (std::size_t b = 0; b < bands; ++b) {
        packed += band[b].out.size();
        const std::size_t rows = std::min(height - b * rows_per_band, rows_per_band);
        adler = adler32_combine(adler, band[b].adler, static_cast<z_off_t>(rows * row_bytes));
    }
    return png_file(image, packed, [&](std::uint8_t* p) {
        p[0] = 0x78;
        p[1] = 0x01;
        p += 2;
        for (const Band& d : band) {
            std::memcpy(p, d.out.data(), d.out.size());
            p += d.out.size();
        }
        put32(p, static_cast<std::uint32_t>(adler));
    });
}

}  // namespace

std::string_view png_encoder_version() {
    return "shadelab-png-2/libdeflate-" LIBDEFLATE_VERSION_STRING;
}

std::vector<std::uint8_t> encode_png(const core::Image8& image, const PngOptions& options,
                                     core::Executor* executor) {
    if (image.width <= 0 || image.height <= 0) return {};  // PNG has no empty image
    const int level = std::clamp(options.compression_level, 0, 12);
    if (level == 1) return encode_bands(image, options.filter.value_or(PngFilter::kUp), executor);
    const PngFilter filter = options.filter.value_or(PngFilter::kNone);
    const std::size_t row_bytes = 1 + std::size_t(image.width) * 3;
    const std::size_t raw_size = row_bytes * std::size_t(image.height);

    libdeflate_compressor* compressor = compressor_for(level);
    if (compressor == nullptr) throw std::bad_alloc();
    const std::size_t bound = libdeflate_zlib_compress_bound(compressor, raw_size);

    // Filter the rows into the scratch buffer, and compress them behind.
    std::unique_ptr<std::uint8_t[]> own;
    std::uint8_t* raw = nullptr;
    if (raw_size + bound <= kKeptScratch) {
        raw = kept_scratch(raw_size + bound);
    } else {
        own.reset(new std::uint8_t[raw_size + bound]);
        raw = own.get();
    }
    for (int y = 0; y < image.height; ++y)
        filter_row(image, y, filter, raw + row_bytes * std::size_t(y));
    std::uint8_t* const zlib = raw + raw_size;
    const std::size_t packed = libdeflate_zlib_compress(compressor, raw, raw_size, zlib, bound);
    if (packed == 0) throw std::runtime_error("PNG encoding: the compressed rows did not fit");
    return png_file(image, packed, [&](std::uint8_t* p) { std::memcpy(p, zlib, packed); });
}

namespace {
std::atomic<std::uint64_t> g_png_decodes{0};
}  // namespace

std::uint64_t png_decodes() noexcept { return g_png_decodes.load(std::memory_order_relaxed); }

std::expected<PngSize, Problem> check_png_header(std::span<const std::uint8_t> bytes,
                                                 const Limits& limits, const std::string& pointer) {
    static constexpr unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
        return std::unexpected(invalid_field(pointer, "is not a PNG image"));

    // Read the header only: the IHDR chunk is the first chunk of every valid PNG, so its
    // dimensions are known before OIIO allocates or inflates anything.
    if (bytes.size() < kPngHeaderBytes)
        return std::unexpected(invalid_field(pointer, "is a truncated PNG"));
    auto be32 = [&](std::size_t off) {
        return (std::uint32_t(bytes[off]) << 24) | (std::uint32_t(bytes[off + 1]) << 16) |
               (std::uint32_t(bytes[off + 2]) << 8) | std::uint32_t(bytes[off + 3]);
    };
    if (std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
        return std::unexpected(invalid_field(pointer, "is not a valid PNG (no IHDR chunk)"));
    const std::uint32_t w = be32(16), h = be32(20);
    if (w == 0 || h == 0)
        return std::unexpected(invalid_field(pointer, "is a PNG with zero width or height"));
    if (w > static_cast<std::uint32_t>(limits.max_dimension) ||
        h > static_cast<std::uint32_t>(limits.max_dimension) ||
        std::int64_t(w) * std::int64_t(h) > limits.max_pixels) {
        return std::unexpected(too_large("PNG of " + std::to_string(w) + "x" + std::to_string(h) +
                                             " exceeds the limits (" +
                                             std::to_string(limits.max_dimension) + " per side, " +
                                             std::to_string(limits.max_pixels) + " pixels)",
                                         pointer));
    }
    return PngSize{static_cast<int>(w), static_cast<int>(h)};
}

std::expected<core::Image8, Problem> decode_png(std::span<const std::uint8_t> bytes,
                                                const Limits& limits, const std::string& pointer) {
    g_png_decodes.fetch_add(1, std::memory_order_relaxed);
    auto size = check_png_header(bytes, limits, pointer);
    if (!size) return std::unexpected(std::move(size.error()));
    const auto w = static_cast<std::uint32_t>(size->width);
    const auto h = static_cast<std::uint32_t>(size->height);
    auto be32 = [&](std::size_t off) {
        return (std::uint32_t(bytes[off]) << 24) | (std::uint32_t(bytes[off + 1]) << 16) |
               (std::uint32_t(bytes[off + 2]) << 8) | std::uint32_t(bytes[off + 3]);
    };

    // Walk the chunks to IEND (length, type, data, CRC each). A file cut short is refused here
    // with a clear message, before libpng's read-past-the-end path (a longjmp through OIIO's
    // reader, after which LeakSanitizer reports OIIO's error string as leaked).
    {
        std::size_t off = 8;
        bool complete = false;
        while (bytes.size() - off >= 12) {
            const std::uint32_t len = be32(off);
            if (len > 0x7FFFFFFFu || bytes.size() - off - 12 < len) break;
            const bool is_iend = std::memcmp(bytes.data() + off + 4, "IEND", 4) == 0;
            off += 12 + std::size_t(len);
            if (is_iend) {
                complete = true;
                break;
            }
        }
        if (!complete)
            return std::unexpected(invalid_field(pointer, "is a truncated PNG (no IEND chunk)"));
    }

    OIIO::Filesystem::IOMemReader proxy(const_cast<std::uint8_t*>(bytes.data()), bytes.size());
    auto in = OIIO::ImageInput::create("png");
    if (!in) return std::unexpected(invalid_field(pointer, "cannot be decoded (no PNG reader)"));
    in->set_ioproxy(&proxy);
    OIIO::ImageSpec spec;
    // Keep colours as stored: OIIO would otherwise premultiply them by alpha (a pixel of alpha 0
    // would read black), but alpha is ignored here, so RGB must be the file's own.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    if (!in->open("memory.png", spec, config)) {
        (void)OIIO::geterror();
        return std::unexpected(invalid_field(pointer, "is not a valid PNG: " + in->geterror()));
    }
    if (spec.width != int(w) || spec.height != int(h) || spec.nchannels < 1 ||
        spec.nchannels > 4) {
        return std::unexpected(invalid_field(pointer, "is a PNG of an unsupported layout"));
    }
    const int nc = spec.nchannels;
    std::vector<std::uint8_t> raw(std::size_t(w) * std::size_t(h) * std::size_t(nc));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, raw.data())) {
        return std::unexpected(invalid_field(pointer, "is a corrupt PNG: " + in->geterror()));
    }
    in->close();

    core::Image8 img(static_cast<int>(w), static_cast<int>(h));
    const std::size_t n = std::size_t(w) * std::size_t(h);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* s = raw.data() + i * std::size_t(nc);
        std::uint8_t* d = img.rgb.data() + i * 3;
        if (nc >= 3) {
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
        } else {  // grey or grey+alpha
            d[0] = d[1] = d[2] = s[0];
        }
    }
    return img;
}

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string base64_encode(std::span<const std::uint8_t> bytes) {
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 3 <= bytes.size(); i += 3) {
        const std::uint32_t v = (std::uint32_t(bytes[i]) << 16) | (std::uint32_t(bytes[i + 1]) << 8) |
                                std::uint32_t(bytes[i + 2]);
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += kAlphabet[(v >> 6) & 63];
        out += kAlphabet[v & 63];
    }
    if (const std::size_t rest = bytes.size() - i; rest > 0) {
        std::uint32_t v = std::uint32_t(bytes[i]) << 16;
        if (rest == 2) v |= std::uint32_t(bytes[i + 1]) << 8;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

namespace {

/// Checks all of `text` as strict base64 (white space skipped; at most two '=', nothing after
/// them) and decodes its first `max_bytes` bytes; nullopt when any character is refused.
std::optional<std::vector<std::uint8_t>> base64_scan(std::string_view text, std::size_t max_bytes) {
    static const auto table = [] {
        std::array<int, 256> t{};
        t.fill(-1);
        for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = i;
        return t;
    }();
    std::vector<std::uint8_t> out;
    out.reserve(std::min(max_bytes, text.size() / 4 * 3));
    std::uint32_t acc = 0;
    int bits = 0;
    int pad = 0;
    for (char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
        if (c == '=') {
            ++pad;
            continue;
        }
        if (pad > 0 || table[c] < 0) return std::nullopt;  // data after padding, or a bad byte
        acc = (acc << 6) | std::uint32_t(table[c]);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            if (out.size() < max_bytes) out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
        }
    }
    if (pad > 2) return std::nullopt;
    return out;
}

Problem base64_problem(std::string_view text, const std::string& pointer) {
    return invalid_field(pointer, text.starts_with("data:")
                                      ? "must be bare base64, without a data: URL prefix"
                                      : "is not valid base64");
}

}  // namespace

std::optional<std::vector<std::uint8_t>> base64_decode(std::string_view text) {
    return base64_scan(text, std::numeric_limits<std::size_t>::max());
}

std::expected<PngSize, Problem> check_png_base64(std::string_view text, const Limits& limits,
                                                 const std::string& pointer) {
    auto head = base64_scan(text, kPngHeaderBytes);
    if (!head) return std::unexpected(base64_problem(text, pointer));
    return check_png_header(*head, limits, pointer);
}

std::expected<core::Image8, Problem> decode_png_base64(std::string_view text, const Limits& limits,
                                                       const std::string& pointer) {
    auto bytes = base64_decode(text);
    if (!bytes) return std::unexpected(base64_problem(text, pointer));
    return decode_png(*bytes, limits, pointer);
}

}  // namespace shadelab::api
