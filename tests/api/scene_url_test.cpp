// The `scene` parameter of the GET image routes against encodings made elsewhere: Python's
// zlib.compress + base64.urlsafe_b64encode (Kroki's recipe) and raw deflate streams written with
// zlib's deflate here, not by the code under test; then every way the text can be malformed.
#include "api/scene_url.h"

#include <string>

#include <gtest/gtest.h>
#include <zlib.h>

namespace shadelab::api {
namespace {

constexpr std::size_t kLimit = 1 << 20;
const std::string kBody = R"({"width": 8, "height": 4, "shapes": []})";

/// base64url of `bytes`, unpadded (written here from RFC 4648's table).
std::string b64url(const std::string& bytes) {
    static constexpr char kA[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
    std::string out;
    unsigned acc = 0;
    int bits = 0;
    for (unsigned char c : bytes) {
        acc = (acc << 8) | c;
        bits += 8;
        while (bits >= 6) {
            bits -= 6;
            out += kA[(acc >> bits) & 63];
        }
    }
    if (bits > 0) out += kA[(acc << (6 - bits)) & 63];
    return out;
}

/// `text` deflated by zlib with `window_bits` (15 zlib format, -15 raw), optional dictionary.
std::string deflate_with(const std::string& text, int window_bits, const std::string& dict = "") {
    z_stream zs{};
    EXPECT_EQ(deflateInit2(&zs, 9, Z_DEFLATED, window_bits, 8, Z_DEFAULT_STRATEGY), Z_OK);
    if (!dict.empty())
        deflateSetDictionary(&zs, reinterpret_cast<const Bytef*>(dict.data()),
                             static_cast<uInt>(dict.size()));
    std::string out(deflateBound(&zs, static_cast<uLong>(text.size())), '\0');
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
    zs.avail_in = static_cast<uInt>(text.size());
    zs.next_out = reinterpret_cast<Bytef*>(out.data());
    zs.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

void expect_scene_problem(const std::string& encoded, int status, const std::string& words) {
    auto r = decode_scene(encoded, kLimit);
    ASSERT_FALSE(r.has_value()) << encoded;
    EXPECT_EQ(r.error().status, status) << r.error().detail;
    ASSERT_EQ(r.error().errors.size(), 1u);
    EXPECT_EQ(r.error().errors[0].pointer, "/scene");
    EXPECT_NE(r.error().detail.find(words), std::string::npos) << r.error().detail;
}

TEST(SceneUrl, ReadsPythonsZlibWithAndWithoutPadding) {
    // python3: base64.urlsafe_b64encode(zlib.compress(body, 9))
    const std::string padded = "eNqrVirPTCnJULJSsNBRUMpIzUzPKAFyTICc4ozEgtRiICc6thYA6YcLrA==";
    EXPECT_EQ(decode_scene(padded, kLimit).value(), kBody);
    EXPECT_EQ(decode_scene(padded.substr(0, padded.size() - 2), kLimit).value(), kBody);
}

TEST(SceneUrl, ReadsPythonsRawDeflate) {
    // python3: zlib.compressobj(9, zlib.DEFLATED, -15), then urlsafe_b64encode
    EXPECT_EQ(decode_scene("q1Yqz0wpyVCyUrDQUVDKSM1MzygBckyAnOKMxILUYiAnOrYWAA==", kLimit).value(),
              kBody);
}

TEST(SceneUrl, EncodeIsReadBackAndIsAZlibStream) {
    const std::string e = encode_scene(kBody);
    EXPECT_EQ(e.find('='), std::string::npos);
    EXPECT_EQ(decode_scene(e, kLimit).value(), kBody);
    // "eN" is the base64 of the 0x78 0xDA header zlib writes at level 9.
    EXPECT_EQ(e.substr(0, 2), "eN");
}

TEST(SceneUrl, RawAndZlibOfEveryLengthUpTo300) {
    std::string text;
    for (int n = 0; n <= 300; ++n) {
        EXPECT_EQ(decode_scene(b64url(deflate_with(text, 15)), kLimit).value(), text) << n;
        EXPECT_EQ(decode_scene(b64url(deflate_with(text, -15)), kLimit).value(), text) << n;
        text += static_cast<char>('a' + (n * 7) % 26);
    }
}

TEST(SceneUrl, MalformedBase64IsA422) {
    expect_scene_problem("", 422, "empty");
    expect_scene_problem("eNqr+Vir", 422, "base64url writes '-' and '_'");
    expect_scene_problem("eNqr/Vir", 422, "'/' at offset 4");
    expect_scene_problem("eNq rV", 422, "offset 3");
    expect_scene_problem(std::string("eN\0r", 4), 422, "byte 0");
    expect_scene_problem("eNqrV", 422, "length no encoding gives");
    expect_scene_problem("eNqrVi=", 422, "padding");
    expect_scene_problem("eNqrV===", 422, "padding");
    expect_scene_problem("eN=qrV", 422, "'=' at offset 2");
}

TEST(SceneUrl, MalformedStreamsAreA422) {
    const std::string z = deflate_with(kBody, 15);
    // Not deflate at all: a stored block header whose lengths disagree.
    expect_scene_problem(b64url(std::string("\x00\x05\x00\x00\x00", 5)), 422, "not a valid raw");
    // Cut short, at every length.
    for (std::size_t n = 0; n + 1 < z.size(); ++n) {
        auto r = decode_scene(b64url(z.substr(0, n)), kLimit);
        ASSERT_FALSE(r.has_value()) << n;
        EXPECT_EQ(r.error().status, 422) << n;
    }
    expect_scene_problem(b64url(z.substr(0, z.size() - 1)), 422, "truncated");
    // A wrong Adler-32.
    std::string bad = z;
    bad.back() = static_cast<char>(bad.back() ^ 1);
    expect_scene_problem(b64url(bad), 422, "not a valid zlib stream");
    // Bytes after the end.
    expect_scene_problem(b64url(z + "xy"), 422, "2 bytes follow");
    // A preset dictionary.
    expect_scene_problem(b64url(deflate_with(kBody, 15, "width height")), 422, "dictionary");
}

TEST(SceneUrl, ABombStopsAtTheLimit) {
    // 16 MiB of spaces deflate to about 16 KiB; the limit is 1 MiB.
    const std::string big(16u << 20, ' ');
    const std::string e = b64url(deflate_with(big, 15));
    ASSERT_LT(e.size(), 40'000u);
    expect_scene_problem(e, 413, "more than the body limit of 1048576 bytes");
    // Exactly at the limit passes; one byte more does not.
    const std::string at(kLimit, ' ');
    EXPECT_EQ(decode_scene(encode_scene(at), kLimit).value().size(), kLimit);
    auto over = decode_scene(encode_scene(at + " "), kLimit);
    ASSERT_FALSE(over.has_value());
    EXPECT_EQ(over.error().status, 413);
}

}  // namespace
}  // namespace shadelab::api
