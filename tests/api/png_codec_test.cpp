#include "api/png_codec.h"

#include "core/common/thread_pool.h"

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <cmath>
#include <random>

namespace shadelab::api {
namespace {

core::Image8 noise_image(int w, int h, unsigned seed) {
    core::Image8 img(w, h);
    std::mt19937 rng(seed);
    for (auto& b : img.rgb) b = static_cast<std::uint8_t>(rng() & 0xFF);
    return img;
}

/// A smoothly shaded disc on black, like a render (long runs and gentle gradients).
core::Image8 shaded_image(int w, int h) {
    core::Image8 img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double dx = (x - w / 2.0) / (0.4 * w), dy = (y - h / 2.0) / (0.4 * h);
            const double r2 = dx * dx + dy * dy;
            const double v = r2 < 1 ? 0.1 + 0.9 * std::sqrt(1 - r2) * (0.6 - 0.4 * dx) : 0;
            img.set(x, y, {core::quantize(v), core::quantize(v * 0.5), core::quantize(v * 0.2)});
        }
    return img;
}

/// Decodes with libpng's simplified API (an independent reader: libpng checks every chunk's CRC
/// and inflates with zlib, not with the encoder's libdeflate).
std::optional<core::Image8> decode_with_libpng(const std::vector<std::uint8_t>& png) {
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&image, png.data(), png.size())) return std::nullopt;
    image.format = PNG_FORMAT_RGB;
    core::Image8 out(static_cast<int>(image.width), static_cast<int>(image.height));
    const bool ok = png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr) != 0;
    const bool clean = (image.warning_or_error & PNG_IMAGE_ERROR) == 0;
    png_image_free(&image);
    if (!ok || !clean) return std::nullopt;
    return out;
}

TEST(Png, RoundTripsExactlyThroughOpenImageIOAndLibpng) {
    const PngFilter filters[] = {PngFilter::kNone, PngFilter::kSub, PngFilter::kUp,
                                 PngFilter::kAverage, PngFilter::kPaeth};
    for (const core::Image8& img : {noise_image(37, 23, 1), shaded_image(64, 48), core::Image8(1, 1)}) {
        for (int level : {0, 1, 6, 9, 12})
            for (PngFilter filter : filters) {
                const auto png = encode_png(img, {level, filter});
                ASSERT_FALSE(png.empty());
                const auto trace = ::testing::Message()
                                   << img.width << "x" << img.height << " level " << level
                                   << " filter " << static_cast<int>(filter);
                auto back = decode_png(png, Limits{}, "/image");  // OpenImageIO
                ASSERT_TRUE(back.has_value()) << back.error().detail << trace;
                EXPECT_EQ(back->width, img.width) << trace;
                EXPECT_EQ(back->height, img.height) << trace;
                EXPECT_EQ(back->rgb, img.rgb) << trace;
                auto direct = decode_with_libpng(png);
                ASSERT_TRUE(direct.has_value()) << "libpng refused it" << trace;
                EXPECT_EQ(direct->width, img.width) << trace;
                EXPECT_EQ(direct->rgb, img.rgb) << trace;
            }
    }
}

TEST(Png, FileLayoutIsSignatureIhdrIdatIend) {
    const auto png = encode_png(shaded_image(40, 30));
    const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    ASSERT_GT(png.size(), 8u + 25 + 12 + 12);
    EXPECT_TRUE(std::equal(signature, signature + 8, png.begin()));
    EXPECT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
    EXPECT_EQ(png[24], 8);  // bit depth
    EXPECT_EQ(png[25], 2);  // RGB
    EXPECT_EQ(std::string(png.begin() + 37, png.begin() + 41), "IDAT");
    EXPECT_EQ(std::string(png.end() - 8, png.end() - 4), "IEND");
}

TEST(Png, CompressionLevelTradesSizeForSpeed) {
    // ?png_compression=0..9 passes the level through: 0 stores the rows (larger than the raw
    // pixels), each higher level is no larger on a render-like image, and 9 is clearly smaller.
    const core::Image8 img = shaded_image(256, 256);
    std::vector<std::size_t> sizes;
    for (int level = 0; level <= 9; ++level) sizes.push_back(encode_png(img, {level}).size());
    EXPECT_GT(sizes[0], img.rgb.size());
    EXPECT_LT(sizes[1], sizes[0] / 4);
    EXPECT_LT(sizes[9], sizes[1]);
    for (int level = 2; level <= 9; ++level) EXPECT_LE(sizes[level], sizes[1]) << level;
}

TEST(Png, EncodingIsDeterministic) {
    // Also across levels used in between: a compressor kept per thread carries no state over.
    const core::Image8 img = noise_image(64, 64, 2);
    const auto first = encode_png(img);
    (void)encode_png(shaded_image(128, 128), {1});
    (void)encode_png(img, {9});
    EXPECT_EQ(first, encode_png(img));
}

/// The IDAT data of a PNG of one IDAT (as encode_png writes it).
std::vector<std::uint8_t> idat_of(const std::vector<std::uint8_t>& png) {
    const std::size_t off = 8 + 25;  // signature, IHDR
    const std::size_t len = (std::size_t(png[off]) << 24) | (std::size_t(png[off + 1]) << 16) |
                            (std::size_t(png[off + 2]) << 8) | std::size_t(png[off + 3]);
    return {png.begin() + static_cast<std::ptrdiff_t>(off + 8),
            png.begin() + static_cast<std::ptrdiff_t>(off + 8 + len)};
}

/// Inflates a zlib stream with zlib (an independent decoder), insisting on one stream that ends
/// exactly at the end of the data with a correct Adler-32.
std::optional<std::vector<std::uint8_t>> inflate_with_zlib(const std::vector<std::uint8_t>& z,
                                                           std::size_t expected) {
    std::vector<std::uint8_t> out(expected + 1);
    z_stream s{};
    if (inflateInit(&s) != Z_OK) return std::nullopt;
    s.next_in = const_cast<Bytef*>(z.data());
    s.avail_in = static_cast<uInt>(z.size());
    s.next_out = out.data();
    s.avail_out = static_cast<uInt>(out.size());
    const int rc = inflate(&s, Z_FINISH);
    const bool ok = rc == Z_STREAM_END && s.avail_in == 0;
    out.resize(out.size() - s.avail_out);
    inflateEnd(&s);
    if (!ok) return std::nullopt;
    return out;
}

/// The PNG rows of `img` with `filter` on every row, written out plainly (the reference the
/// inflated stream must equal).
std::vector<std::uint8_t> filtered_rows(const core::Image8& img, int filter) {
    const std::size_t n = std::size_t(img.width) * 3;
    std::vector<std::uint8_t> out;
    for (int y = 0; y < img.height; ++y) {
        out.push_back(static_cast<std::uint8_t>(filter));
        for (std::size_t i = 0; i < n; ++i) {
            const int x = img.rgb[y * n + i];
            const int up = y > 0 ? img.rgb[(y - 1) * n + i] : 0;
            const int left = i >= 3 ? img.rgb[y * n + i - 3] : 0;
            out.push_back(static_cast<std::uint8_t>(filter == 2 ? x - up : filter == 1 ? x - left : x));
        }
    }
    return out;
}

TEST(Png, LevelOneBandsAreOneValidZlibStreamOfTheUpFilteredRows) {
    // Images of one band and of many (the band is about 256 KB of rows), with long runs (more than
    // 258 equal bytes), gradients, noise (stored bands) and one-pixel sizes: zlib must inflate
    // the IDAT to exactly the Up-filtered rows, and libpng and OpenImageIO read the pixels back.
    core::Image8 runs(700, 300, {7, 7, 7});
    for (int x = 0; x < 700; ++x) runs.set(x, 150, {static_cast<std::uint8_t>(x), 0, 255});
    core::Image8 mixed = shaded_image(1024, 300);
    for (int y = 100; y < 140; ++y)  // a band of noise inside a smooth image
        for (int x = 0; x < 1024; ++x)
            mixed.set(x, y, {static_cast<std::uint8_t>((x * 7919 + y * 104729) >> 3),
                             static_cast<std::uint8_t>(x ^ y), static_cast<std::uint8_t>(x * y)});
    const std::vector<core::Image8> images = {core::Image8(1, 1), core::Image8(1, 200),
                                              noise_image(300, 400, 5), shaded_image(512, 512),
                                              runs, mixed};
    for (const core::Image8& img : images) {
        const auto trace = ::testing::Message() << img.width << "x" << img.height;
        const auto png = encode_png(img);
        const auto rows = filtered_rows(img, 2);
        const auto inflated = inflate_with_zlib(idat_of(png), rows.size());
        ASSERT_TRUE(inflated.has_value()) << "zlib refused the stream " << trace;
        EXPECT_EQ(*inflated, rows) << trace;
        auto direct = decode_with_libpng(png);
        ASSERT_TRUE(direct.has_value()) << "libpng refused it " << trace;
        EXPECT_EQ(direct->rgb, img.rgb) << trace;
        auto back = decode_png(png, Limits{}, "/image");
        ASSERT_TRUE(back.has_value()) << back.error().detail << trace;
        EXPECT_EQ(back->rgb, img.rgb) << trace;
    }
    // A large smooth image compresses well (runs of equal filtered bytes); noise is stored, so it
    // grows by a few bytes a 64 KB block only.
    EXPECT_LT(encode_png(shaded_image(512, 512)).size(), 512u * 512 * 3 / 8);
    const auto noise = noise_image(300, 400, 5);
    EXPECT_LT(encode_png(noise).size(), noise.rgb.size() + 400 + 200);
}

TEST(Png, LevelOneBytesDoNotDependOnTheExecutor) {
    const core::Image8 img = shaded_image(900, 700);  // several bands
    const auto alone = encode_png(img);
    core::ThreadPool pool(3);
    EXPECT_EQ(encode_png(img, {}, &pool), alone);
    core::InlineExecutor one;
    EXPECT_EQ(encode_png(img, {}, &one), alone);
}

TEST(Png, EmptyImageGivesNoBytes) { EXPECT_TRUE(encode_png(core::Image8(0, 0)).empty()); }

TEST(Png, GarbageIs422) {
    std::vector<std::uint8_t> junk = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    auto r = decode_png(junk, Limits{}, "/candidate_png_base64");
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().status, 422);
    EXPECT_EQ(r.error().errors.at(0).pointer, "/candidate_png_base64");
}

TEST(Png, TruncatedIs422) {
    auto png = encode_png(noise_image(32, 32, 3));
    png.resize(png.size() / 2);
    auto r = decode_png(png, Limits{}, "/image");
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().status, 422);
}

TEST(Png, HeaderOverLimitsIs413BeforeDecoding) {
    // A valid 8x8 PNG whose IHDR is patched to claim 100000 x 100000: refused from the header.
    auto png = encode_png(core::Image8(8, 8));
    auto put32 = [&](std::size_t off, std::uint32_t v) {
        png[off] = std::uint8_t(v >> 24);
        png[off + 1] = std::uint8_t(v >> 16);
        png[off + 2] = std::uint8_t(v >> 8);
        png[off + 3] = std::uint8_t(v);
    };
    put32(16, 100000);
    put32(20, 100000);
    auto r = decode_png(png, Limits{}, "/image");
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().status, 413);
}

TEST(Base64, RoundTripsAndRejectsJunk) {
    for (std::size_t n = 0; n < 10; ++n) {
        std::vector<std::uint8_t> v;
        for (std::size_t i = 0; i < n; ++i) v.push_back(std::uint8_t(i * 37 + 1));
        auto text = base64_encode(v);
        EXPECT_EQ(text.size() % 4, 0u);
        auto back = base64_decode(text);
        ASSERT_TRUE(back.has_value());
        EXPECT_EQ(*back, v);
    }
    EXPECT_EQ(base64_encode(std::vector<std::uint8_t>{'M', 'a', 'n'}), "TWFu");
    EXPECT_FALSE(base64_decode("TW*u").has_value());
    EXPECT_FALSE(base64_decode("TQ==TQ==").has_value());
}

}  // namespace
}  // namespace shadelab::api
