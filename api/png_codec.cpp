#include "api/png_codec.h"

#include <cstring>
#include <optional>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace shadelab::api {

namespace OIIO = OIIO_NAMESPACE;

std::vector<std::uint8_t> encode_png(const core::Image8& image, const PngOptions& options) {
    std::vector<unsigned char> buffer;
    OIIO::Filesystem::IOVecOutput proxy(buffer);
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("png:compressionLevel", options.compression_level);
    if (options.filter != 0) spec.attribute("png:filter", options.filter);
    auto out = OIIO::ImageOutput::create("png");
    if (!out) return {};
    out->set_ioproxy(&proxy);
    if (!out->open("memory.png", spec)) return {};
    out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data());
    out->close();
    return std::vector<std::uint8_t>(buffer.begin(), buffer.end());
}

std::expected<core::Image8, Problem> decode_png(std::span<const std::uint8_t> bytes,
                                                const Limits& limits, const std::string& pointer) {
    static constexpr unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
        return std::unexpected(invalid_field(pointer, "is not a PNG image"));

    // Read the header only: the IHDR chunk is the first chunk of every valid PNG, so its
    // dimensions are known before OIIO allocates or inflates anything.
    if (bytes.size() < 33) return std::unexpected(invalid_field(pointer, "is a truncated PNG"));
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

std::optional<std::vector<std::uint8_t>> base64_decode(std::string_view text) {
    static const auto table = [] {
        std::array<int, 256> t{};
        t.fill(-1);
        for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = i;
        return t;
    }();
    std::vector<std::uint8_t> out;
    out.reserve(text.size() / 4 * 3);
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
            out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
        }
    }
    if (pad > 2) return std::nullopt;
    return out;
}

}  // namespace shadelab::api
