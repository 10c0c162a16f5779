#include "api/png_codec.h"

#include <gtest/gtest.h>

#include <random>

namespace shadelab::api {
namespace {

core::Image8 noise_image(int w, int h, unsigned seed) {
    core::Image8 img(w, h);
    std::mt19937 rng(seed);
    for (auto& b : img.rgb) b = static_cast<std::uint8_t>(rng() & 0xFF);
    return img;
}

TEST(Png, RoundTripsExactly) {
    const core::Image8 img = noise_image(37, 23, 1);
    for (int level : {0, 1, 6, 9}) {
        auto png = encode_png(img, {level, 0});
        ASSERT_FALSE(png.empty());
        auto back = decode_png(png, Limits{}, "/image");
        ASSERT_TRUE(back.has_value()) << back.error().detail;
        EXPECT_EQ(back->width, 37);
        EXPECT_EQ(back->height, 23);
        EXPECT_EQ(back->rgb, img.rgb) << "level " << level;
    }
}

TEST(Png, EncodingIsDeterministic) {
    const core::Image8 img = noise_image(64, 64, 2);
    EXPECT_EQ(encode_png(img), encode_png(img));
}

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
