// Decoding the `scene` of the GET image routes: base64url, then zlib's inflate with a bounded
// output. zlib (not libdeflate) because its inflate streams: the output grows chunk by chunk and
// stops at the body limit, so a decompression bomb costs at most the limit, with no buffer of the
// limit's size allocated up front for every URL; it also reads both the zlib and the raw format.
#include "api/scene_url.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <zlib.h>

namespace shadelab::api {

namespace {

Problem scene_problem(std::string message) {
    return invalid_field(std::string(kScenePointer), std::move(message));
}

int base64url_value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '-') return 62;
    if (c == '_') return 63;
    return -1;
}

std::expected<std::vector<std::uint8_t>, Problem> base64url_decode(std::string_view text) {
    // Padding: optional, but complete when present.
    std::size_t pad = 0;
    while (pad < text.size() && pad < 3 && text[text.size() - 1 - pad] == '=') ++pad;
    if (pad > 0) {
        if (pad > 2 || text.size() % 4 != 0)
            return std::unexpected(scene_problem(
                "scene: '=' padding must make the length a multiple of 4 (or be left out)"));
        text.remove_suffix(pad);
    }
    if (text.size() % 4 == 1)
        return std::unexpected(
            scene_problem("scene: the base64url text has a length no encoding gives"));
    std::vector<std::uint8_t> out;
    out.reserve(text.size() / 4 * 3 + 2);
    std::uint32_t acc = 0;
    int bits = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const int v = base64url_value(text[i]);
        if (v < 0) {
            const auto c = static_cast<unsigned char>(text[i]);
            std::string shown = c >= 0x21 && c < 0x7f ? "'" + std::string(1, text[i]) + "'"
                                                      : "byte " + std::to_string(c);
            std::string hint = text[i] == '+' || text[i] == '/' || text[i] == ' '
                                   ? " (base64url writes '-' and '_' for '+' and '/')"
                                   : "";
            return std::unexpected(scene_problem("scene: " + shown + " at offset " +
                                                 std::to_string(i) +
                                                 " is not a base64url character" + hint));
        }
        acc = (acc << 6) | static_cast<std::uint32_t>(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<std::uint8_t>(acc >> bits));
            acc &= (1u << bits) - 1;
        }
    }
    return out;
}

/// True when the first two bytes are a zlib header (RFC 1950: method 8, window <= 32 KiB,
/// header check); one that asks for a preset dictionary is refused later, by name.
bool looks_like_zlib(const std::vector<std::uint8_t>& data) {
    if (data.size() < 2) return false;
    const unsigned cmf = data[0], flg = data[1];
    return (cmf & 0x0f) == 8 && (cmf >> 4) <= 7 && (cmf * 256 + flg) % 31 == 0;
}

}  // namespace

std::expected<std::string, Problem> decode_scene(std::string_view encoded, std::size_t max_bytes) {
    if (encoded.empty()) return std::unexpected(scene_problem("scene is empty"));
    auto compressed = base64url_decode(encoded);
    if (!compressed) return std::unexpected(std::move(compressed.error()));
    const bool zlib_format = looks_like_zlib(*compressed);

    z_stream zs{};
    if (inflateInit2(&zs, zlib_format ? 15 : -15) != Z_OK)
        return std::unexpected(Problem{503, "", "out of memory while inflating the scene", {}});
    struct End {
        z_stream* s;
        ~End() { inflateEnd(s); }
    } end{&zs};

    zs.next_in = compressed->data();
    zs.avail_in = static_cast<uInt>(compressed->size());
    std::string out;
    constexpr std::size_t kChunk = 64 << 10;
    int rc = Z_OK;
    while (rc != Z_STREAM_END) {
        // Room for at most one byte past the limit: enough to know it was passed.
        const std::size_t room = std::min(kChunk, max_bytes + 1 - out.size());
        const std::size_t old = out.size();
        out.resize(old + room);
        zs.next_out = reinterpret_cast<Bytef*>(out.data() + old);
        zs.avail_out = static_cast<uInt>(room);
        rc = inflate(&zs, Z_NO_FLUSH);
        out.resize(old + (room - zs.avail_out));
        if (out.size() > max_bytes)
            return std::unexpected(too_large(
                "scene inflates to more than the body limit of " + std::to_string(max_bytes) +
                    " bytes; POST the body instead",
                std::string(kScenePointer)));
        if (rc == Z_STREAM_END) break;
        if (rc == Z_NEED_DICT)
            return std::unexpected(scene_problem("scene: a zlib stream with a preset dictionary"));
        if (rc == Z_DATA_ERROR)
            return std::unexpected(scene_problem(
                std::string("scene: not a valid ") + (zlib_format ? "zlib" : "raw deflate") +
                " stream (" + (zs.msg ? zs.msg : "data error") + ")"));
        if (rc == Z_MEM_ERROR)
            return std::unexpected(Problem{503, "", "out of memory while inflating the scene", {}});
        // Z_BUF_ERROR or Z_OK with all input read and room left: the stream is cut short.
        if (zs.avail_in == 0 && zs.avail_out > 0)
            return std::unexpected(scene_problem("scene: the compressed stream is truncated"));
    }
    if (zs.avail_in != 0)
        return std::unexpected(
            scene_problem("scene: " + std::to_string(zs.avail_in) +
                          " bytes follow the end of the compressed stream"));
    return out;
}

std::string encode_scene(std::string_view text) {
    uLongf size = compressBound(static_cast<uLong>(text.size()));
    std::vector<Bytef> buf(size);
    compress2(buf.data(), &size, reinterpret_cast<const Bytef*>(text.data()),
              static_cast<uLong>(text.size()), 9);
    static constexpr char kAlphabet[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
    std::string out;
    out.reserve((size + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 3 <= size; i += 3) {
        const std::uint32_t v = (std::uint32_t{buf[i]} << 16) | (std::uint32_t{buf[i + 1]} << 8) |
                                buf[i + 2];
        for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
    }
    if (size - i == 1) {
        const std::uint32_t v = std::uint32_t{buf[i]} << 16;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
    } else if (size - i == 2) {
        const std::uint32_t v = (std::uint32_t{buf[i]} << 16) | (std::uint32_t{buf[i + 1]} << 8);
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += kAlphabet[(v >> 6) & 63];
    }
    return out;
}

}  // namespace shadelab::api
