#include "core/compare/image_compare.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace shadelab::core {
namespace {

namespace OIIO = OIIO_NAMESPACE;

Image8 noise_image(int w, int h, std::mt19937& rng) {
    Image8 img(w, h);
    for (auto& b : img.rgb) b = static_cast<std::uint8_t>(rng() & 0xFF);
    return img;
}

/// `base` with small random perturbations on some channels and a few large ones.
Image8 perturbed(const Image8& base, std::mt19937& rng) {
    Image8 out = base;
    std::uniform_int_distribution<int> small(-8, 8), pick(0, 99);
    for (auto& b : out.rgb) {
        const int p = pick(rng);
        int v = b;
        if (p < 30) v += small(rng);
        else if (p < 32) v = int(rng() & 0xFF);
        b = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
    }
    return out;
}

/// The definitions of the v1 API evaluated directly in doubles, pixel by pixel, with a naive
/// neighbourhood search: the oracle the implementation is held to.
struct Direct {
    double max_error = 0, mean_error = 0, rmse = 0;
    std::int64_t failed = 0;
    bool hard = false;
};

Direct direct(const Image8& a, const Image8& b, const CompareOptions& o) {
    Direct d;
    double sum = 0, sum_sq = 0;
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            double pixel_max = 0;
            for (int c = 0; c < 3; ++c) {
                const double e = std::abs(a.at(x, y)[c] / 255.0 - b.at(x, y)[c] / 255.0);
                sum += e;
                sum_sq += e * e;
                pixel_max = std::max(pixel_max, e);
            }
            d.max_error = std::max(d.max_error, pixel_max);
            bool passes = pixel_max <= o.threshold + 1e-12;
            bool hard = pixel_max > o.hard_fail + 1e-12;
            if (o.aliasing_tolerance) {
                for (int dy = -1; dy <= 1; ++dy) {
                    for (int dx = -1; dx <= 1; ++dx) {
                        if (!a.contains(x + dx, y + dy)) continue;
                        bool all = true;
                        for (int c = 0; c < 3; ++c) {
                            const double e = std::abs(a.at(x + dx, y + dy)[c] / 255.0 -
                                                      b.at(x, y)[c] / 255.0);
                            if (e > o.threshold + 1e-12) all = false;
                        }
                        if (all) passes = true, hard = false;
                    }
                }
            }
            if (!passes) ++d.failed;
            if (hard) d.hard = true;
        }
    }
    const double n = 3.0 * a.width * a.height;
    d.mean_error = sum / n;
    d.rmse = std::sqrt(sum_sq / n);
    return d;
}

OIIO::ImageBuf to_imagebuf(const Image8& img) {
    OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
    OIIO::ImageBuf buf(spec);
    buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, img.rgb.data());
    return buf;
}

/// A w x h image, black left of column `edge` and white from it on.
Image8 vertical_edge(int w, int h, int edge) {
    Image8 img(w, h);
    for (int y = 0; y < h; ++y) img.fill_span(y, edge, w, {255, 255, 255});
    return img;
}

TEST(ImageCompare, IdenticalImagesPassWithZeroError) {
    std::mt19937 rng(1);
    const Image8 img = noise_image(33, 17, rng);
    auto r = compare_images(img, img, {});
    ASSERT_TRUE(r.has_value());
    EXPECT_TRUE(r->pass);
    EXPECT_EQ(r->max_error, 0.0);
    EXPECT_EQ(r->mean_error, 0.0);
    EXPECT_EQ(r->rmse, 0.0);
    EXPECT_FALSE(r->psnr.has_value());
    EXPECT_EQ(r->pixels_failed, 0);
    EXPECT_EQ(r->percent_failed, 0.0);
    EXPECT_EQ(r->max_x, -1);
    EXPECT_EQ(r->diff.width, 33);
    EXPECT_EQ(r->diff.height, 17);
}

TEST(ImageCompare, MetricsAgreeWithDirectComputation) {
    std::mt19937 rng(2);
    for (int trial = 0; trial < 200; ++trial) {
        const int w = 1 + int(rng() % 24), h = 1 + int(rng() % 24);
        const Image8 a = noise_image(w, h, rng);
        const Image8 b = perturbed(a, rng);
        CompareOptions o;
        o.threshold = double(rng() % 40) / 255.0 + 0.5 / 255.0;  // never on a byte boundary
        o.hard_fail = double(rng() % 255) / 255.0 + 0.5 / 255.0;
        o.fail_percent = double(rng() % 50);
        o.aliasing_tolerance = (trial % 2) == 1;
        auto r = compare_images(a, b, o);
        ASSERT_TRUE(r.has_value());
        const Direct d = direct(a, b, o);
        EXPECT_NEAR(r->max_error, d.max_error, 1e-12);
        EXPECT_NEAR(r->mean_error, d.mean_error, 1e-12);
        EXPECT_NEAR(r->rmse, d.rmse, 1e-12);
        if (d.rmse > 0) {
            ASSERT_TRUE(r->psnr.has_value());
            EXPECT_NEAR(*r->psnr, 20.0 * std::log10(1.0 / d.rmse), 1e-9);
        }
        EXPECT_EQ(r->pixels_failed, d.failed) << "trial " << trial;
        EXPECT_NEAR(r->percent_failed, 100.0 * double(d.failed) / (w * h), 1e-12);
        EXPECT_EQ(r->hard_failed, d.hard) << "trial " << trial;
        const bool pass = !(100.0 * double(d.failed) / (w * h) > o.fail_percent) && !d.hard;
        EXPECT_EQ(r->pass, pass) << "trial " << trial;
    }
}

TEST(ImageCompare, MetricsAgreeWithOpenImageIOCompareAndIdiffVerdict) {
    // Without the aliasing tolerance the definitions are ImageBufAlgo::compare's, and the
    // verdict is idiff's: nfail > failpercent/100 * npels || maxerror > hardfail.
    std::mt19937 rng(3);
    for (int trial = 0; trial < 50; ++trial) {
        const int w = 2 + int(rng() % 40), h = 2 + int(rng() % 40);
        const Image8 a = noise_image(w, h, rng);
        const Image8 b = perturbed(a, rng);
        CompareOptions o;
        o.threshold = double(rng() % 30) / 255.0 + 0.5 / 255.0;
        o.hard_fail = double(rng() % 255) / 255.0 + 0.5 / 255.0;
        o.fail_percent = double(rng() % 400) / 10.0 + 0.05;
        auto r = compare_images(a, b, o);
        ASSERT_TRUE(r.has_value());
        const auto cr = OIIO::ImageBufAlgo::compare(to_imagebuf(a), to_imagebuf(b),
                                                    float(o.threshold), float(o.threshold));
        // (OIIO 2.4 sets cr.error whenever a pixel fails, so it is not an error flag to check.)
        EXPECT_NEAR(r->max_error, cr.maxerror, 1e-6);
        EXPECT_NEAR(r->mean_error, cr.meanerror, 1e-6);
        EXPECT_NEAR(r->rmse, cr.rms_error, 1e-6);
        if (r->psnr) {
            EXPECT_NEAR(*r->psnr, cr.PSNR, 1e-3);
        }
        EXPECT_EQ(r->pixels_failed, static_cast<std::int64_t>(cr.nfail));
        if (r->max_error > 0) {
            EXPECT_EQ(r->max_x, cr.maxx);
            EXPECT_EQ(r->max_y, cr.maxy);
        }
        const double npels = double(w) * double(h);
        const bool idiff_fail =
            double(cr.nfail) > o.fail_percent / 100.0 * npels || cr.maxerror > o.hard_fail;
        EXPECT_EQ(r->pass, !idiff_fail) << "trial " << trial;
    }
}

TEST(ImageCompare, EdgeShiftedByOnePixelPassesOnlyWithAliasingTolerance) {
    const Image8 reference = vertical_edge(32, 32, 16);
    const Image8 shifted = vertical_edge(32, 32, 17);

    auto strict = compare_images(reference, shifted, {});
    ASSERT_TRUE(strict.has_value());
    EXPECT_FALSE(strict->pass);
    EXPECT_EQ(strict->pixels_failed, 32);  // column 16, black instead of white
    EXPECT_TRUE(strict->hard_failed);      // a full 0 -> 1 difference

    CompareOptions tolerant;
    tolerant.aliasing_tolerance = true;
    auto loose = compare_images(reference, shifted, tolerant);
    ASSERT_TRUE(loose.has_value());
    EXPECT_TRUE(loose->pass);
    EXPECT_EQ(loose->pixels_failed, 0);
    EXPECT_EQ(loose->pixels_forgiven, 32);
    EXPECT_FALSE(loose->hard_failed);
    // The error figures stay pixel to pixel.
    EXPECT_EQ(loose->max_error, 1.0);
    EXPECT_EQ(loose->mean_error, strict->mean_error);
    EXPECT_EQ(loose->rmse, strict->rmse);
}

TEST(ImageCompare, DiagonalEdgeShiftedPassesWithTolerance) {
    Image8 reference(24, 24), shifted(24, 24);
    for (int y = 0; y < 24; ++y) {
        reference.fill_span(y, std::min(24, y), 24, {200, 30, 30});
        shifted.fill_span(y, std::min(24, y + 1), 24, {200, 30, 30});
    }
    CompareOptions tolerant;
    tolerant.aliasing_tolerance = true;
    EXPECT_FALSE(compare_images(reference, shifted, {})->pass);
    EXPECT_TRUE(compare_images(reference, shifted, tolerant)->pass);
}

TEST(ImageCompare, WrongColourIsNotForgivenByTolerance) {
    // A colour that appears nowhere in the reference neighbourhood is a real error.
    Image8 reference(16, 16, {255, 0, 0});
    Image8 candidate = reference;
    for (int y = 4; y < 8; ++y) candidate.fill_span(y, 4, 8, {0, 0, 255});
    CompareOptions tolerant;
    tolerant.aliasing_tolerance = true;
    auto r = compare_images(reference, candidate, tolerant);
    ASSERT_TRUE(r.has_value());
    EXPECT_FALSE(r->pass);
    EXPECT_EQ(r->pixels_failed, 16);
    EXPECT_EQ(r->pixels_forgiven, 0);
    EXPECT_TRUE(r->hard_failed);
}

TEST(ImageCompare, ThresholdIsExclusive) {
    Image8 reference(4, 4, {100, 100, 100});
    CompareOptions o;
    o.threshold = 5.0 / 255.0;
    o.fail_percent = 0;
    Image8 five = reference, six = reference;
    five.set(1, 1, {105, 100, 100});
    six.set(1, 1, {100, 94, 100});
    EXPECT_EQ(compare_images(reference, five, o)->pixels_failed, 0);
    EXPECT_TRUE(compare_images(reference, five, o)->pass);
    EXPECT_EQ(compare_images(reference, six, o)->pixels_failed, 1);
    EXPECT_FALSE(compare_images(reference, six, o)->pass);
}

TEST(ImageCompare, FailPercentAllowsUpToThatShare) {
    // 10 x 10 pixels: each failing pixel is 1 %.
    Image8 reference(10, 10, {0, 0, 0});
    CompareOptions o;
    o.threshold = 0.0;
    o.fail_percent = 2.0;
    o.hard_fail = 1.0;
    Image8 two = reference;
    two.set(0, 0, {10, 0, 0});
    two.set(5, 5, {0, 10, 0});
    Image8 three = two;
    three.set(9, 9, {0, 0, 10});
    auto r2 = compare_images(reference, two, o);
    EXPECT_EQ(r2->percent_failed, 2.0);
    EXPECT_TRUE(r2->pass);
    auto r3 = compare_images(reference, three, o);
    EXPECT_EQ(r3->percent_failed, 3.0);
    EXPECT_FALSE(r3->pass);
}

TEST(ImageCompare, OnePixelOverHardFailFailsTheVerdict) {
    Image8 reference(100, 100, {0, 0, 0});
    Image8 candidate = reference;
    candidate.set(50, 50, {0, 128, 0});  // 128/255 > 0.5: 1 pixel in 10000, 0.01 %
    auto r = compare_images(reference, candidate, {});
    ASSERT_TRUE(r.has_value());
    EXPECT_NEAR(r->percent_failed, 0.01, 1e-12);
    EXPECT_TRUE(r->hard_failed);
    EXPECT_FALSE(r->pass);
    EXPECT_EQ(r->max_x, 50);
    EXPECT_EQ(r->max_y, 50);
    candidate.set(50, 50, {0, 127, 0});  // 127/255 < 0.5
    EXPECT_TRUE(compare_images(reference, candidate, {})->pass);
}

TEST(ImageCompare, HeatMapShowsEachClassOfPixel) {
    Image8 reference(8, 1, {0, 0, 0});
    reference.fill_span(0, 4, 8, {255, 255, 255});
    Image8 candidate = reference;
    candidate.set(0, 0, {3, 0, 0});        // within threshold (5/255)
    candidate.set(1, 0, {40, 0, 0});       // failed, small
    candidate.set(2, 0, {255, 255, 255});  // failed by 1.0, no white neighbour (1,3 are dark)
    candidate.set(3, 0, {255, 255, 255});  // failed, but its neighbour 4 is white: forgiven
    CompareOptions o;
    o.threshold = 5.0 / 255.0;
    o.aliasing_tolerance = true;
    auto r = compare_images(reference, candidate, o);
    ASSERT_TRUE(r.has_value());
    const auto& d = r->diff;
    EXPECT_EQ(d.at(0, 0)[0], 0);
    EXPECT_EQ(d.at(0, 0)[1], 0);
    EXPECT_GT(d.at(0, 0)[2], 90);  // blue
    EXPECT_EQ(d.at(1, 0)[0], 255);  // red, little green
    EXPECT_LT(d.at(1, 0)[1], 80);
    EXPECT_EQ(d.at(2, 0), (Rgb8{255, 255, 255}));  // the largest error is white
    EXPECT_EQ(d.at(3, 0), (Rgb8{0, 200, 0}));      // forgiven: green
    EXPECT_EQ(d.at(5, 0), (Rgb8{63, 63, 63}));     // identical white: grey at a quarter
    EXPECT_EQ(r->pixels_failed, 2);
    EXPECT_EQ(r->pixels_forgiven, 1);
}

TEST(ImageCompare, ToleranceForgivesExactlyWhatItRemovesFromTheFailures) {
    std::mt19937 rng(4);
    for (int trial = 0; trial < 100; ++trial) {
        const int w = 1 + int(rng() % 16), h = 1 + int(rng() % 16);
        const Image8 a = noise_image(w, h, rng);
        const Image8 b = perturbed(a, rng);
        CompareOptions strict;
        strict.threshold = 6.5 / 255.0;
        CompareOptions loose = strict;
        loose.aliasing_tolerance = true;
        auto s = compare_images(a, b, strict);
        auto l = compare_images(a, b, loose);
        EXPECT_EQ(s->pixels_forgiven, 0);
        EXPECT_EQ(l->pixels_failed + l->pixels_forgiven, s->pixels_failed);
        EXPECT_EQ(l->rmse, s->rmse);
    }
}

TEST(ImageCompare, SizeMismatchIsAnError) {
    auto r = compare_images(Image8(4, 4), Image8(4, 5), {});
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(r.error().message.find("4x5"), std::string::npos);
}

TEST(ImageCompare, StopsWhenCanceled) {
    RunControl control;
    control.request_cancel();
    auto r = compare_images(Image8(64, 64), Image8(64, 64), {}, &control);
    ASSERT_FALSE(r.has_value());
    EXPECT_EQ(r.error().code, ErrorCode::kCanceled);
}

}  // namespace
}  // namespace shadelab::core
