#include "core/image/image.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shadelab::core {
namespace {

TEST(Quantize, RoundsHalfUpAfterClamp) {
    // the v1 API: round_half_up(255 * clamp(I, 0, 1)^(1/gamma)).
    EXPECT_EQ(quantize(-0.5), 0);
    EXPECT_EQ(quantize(0.0), 0);
    EXPECT_EQ(quantize(1.0), 255);
    EXPECT_EQ(quantize(7.0), 255);
    EXPECT_EQ(quantize(0.5), 128);              // 127.5 rounds up
    EXPECT_EQ(quantize(0.5 / 255.0), 1);        // 0.5 rounds up
    EXPECT_EQ(quantize(0.49 / 255.0), 0);
    EXPECT_EQ(quantize(std::nan("")), 0);
    EXPECT_EQ(quantize(0.25, 2.0), 128);        // sqrt(0.25) = 0.5
}

TEST(Image8, ConstructorFillsEveryPixel) {
    // Grey fills (one byte value) and colours, at sizes around the doubling copies' steps.
    for (const Rgb8 fill : {Rgb8{0, 0, 0}, Rgb8{7, 7, 7}, Rgb8{1, 2, 3}, Rgb8{255, 0, 128}})
        for (const int w : {1, 2, 3, 5, 64, 101})
            for (const int h : {1, 2, 7}) {
                const Image8 img(w, h, fill);
                ASSERT_EQ(img.rgb.size(), static_cast<std::size_t>(w * h * 3));
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) ASSERT_EQ(img.at(x, y), fill) << w << "x" << h;
            }
}

TEST(Image8, FillSpanIsHalfOpen) {
    Image8 img(4, 2, {1, 2, 3});
    img.fill_span(1, 1, 3, {9, 9, 9});
    EXPECT_EQ(img.at(0, 1), (Rgb8{1, 2, 3}));
    EXPECT_EQ(img.at(1, 1), (Rgb8{9, 9, 9}));
    EXPECT_EQ(img.at(2, 1), (Rgb8{9, 9, 9}));
    EXPECT_EQ(img.at(3, 1), (Rgb8{1, 2, 3}));
    EXPECT_EQ(img.at(1, 0), (Rgb8{1, 2, 3}));
}

TEST(Image8, FillSpanWritesExactlyItsPixelsAtEveryLengthAndOffset) {
    // Against pixel-by-pixel set(): every span of 0..150 pixels at offsets 0..3 of a 160-pixel
    // row (short spans in words, long ones in 16-byte stores, overlapping tails), with distinct
    // bytes in the colour so a pattern out of phase shows.
    const Rgb8 background{1, 2, 3}, colour{200, 30, 60};
    for (int x0 = 0; x0 < 4; ++x0)
        for (int len = 0; len <= 150; ++len) {
            Image8 got(160, 3, background), want(160, 3, background);
            got.fill_span(1, x0, x0 + len, colour);
            for (int x = x0; x < x0 + len; ++x) want.set(x, 1, colour);
            ASSERT_EQ(got.rgb, want.rgb) << "x0 " << x0 << " length " << len;
        }
}

}  // namespace
}  // namespace shadelab::core
