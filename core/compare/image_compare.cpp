#include "core/compare/image_compare.h"

// Image comparison after OpenImageIO's ImageBufAlgo::compare and the verdict of its `idiff` tool.
//
// Method. Both images are 8-bit RGB; a channel value v stands for v / 255 on the 0..1 scale, so
// a byte difference d is an error of d / 255. For every pixel and channel the absolute
// difference is accumulated (sum and sum of squares, in 64-bit integers: exact, so the figures
// do not depend on summation order), giving
//   mean_error = sum |a - b| / (3 N),   rmse = sqrt(sum (a - b)^2 / (3 N)),
//   psnr = 20 log10(1 / rmse)           (undefined, reported as absent, for identical images),
// with N the pixel count, exactly as ImageBufAlgo::compare over three channels. A pixel *fails*
// when any channel differs by more than `threshold` (compare's `nfail`, counted once per pixel).
// idiff's verdict: fail when more than `fail_percent` % of the pixels fail, or when any pixel
// differs by more than `hard_fail` (idiff's -failpercent and -hardfail).
//
// Aliasing tolerance. Rasterized edges of a correct solution may land one pixel away from the
// reference's (a different but valid rounding of a vertex, a half-open rule read the other way).
// With the tolerance on, a candidate pixel is forgiven when some reference pixel of its 3x3
// neighbourhood matches it within `threshold` on every channel: a shifted edge passes, a wrong
// colour does not (no neighbour has it). Forgiven pixels count neither as failed nor for the
// hard bound; the error figures stay pixel to pixel, so they still show the difference.
//
// Thresholds are turned into byte bounds once (the largest d with d / 255 <= threshold), so the
// per-pixel tests are integer comparisons that agree exactly with the 0..1 definitions.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

namespace shadelab::core {

namespace {

/// The largest byte difference d in 0..255 with d / 255 <= limit; -1 when even 0 exceeds it.
int byte_bound(double limit) {
    int bound = -1;
    for (int d = 0; d <= 255; ++d) {
        if (static_cast<double>(d) / 255.0 <= limit) bound = d;
    }
    return bound;
}

/// True when some reference pixel in the 3x3 neighbourhood of (x, y), clipped to the image,
/// is within `bound` of `c` on every channel.
bool neighbour_matches(const Image8& reference, int x, int y, const std::uint8_t* c, int bound) {
    const int x0 = std::max(0, x - 1), x1 = std::min(reference.width - 1, x + 1);
    const int y0 = std::max(0, y - 1), y1 = std::min(reference.height - 1, y + 1);
    for (int ny = y0; ny <= y1; ++ny) {
        for (int nx = x0; nx <= x1; ++nx) {
            const std::uint8_t* r = reference.rgb.data() + reference.index(nx, ny);
            if (std::abs(int(r[0]) - int(c[0])) <= bound &&
                std::abs(int(r[1]) - int(c[1])) <= bound &&
                std::abs(int(r[2]) - int(c[2])) <= bound)
                return true;
        }
    }
    return false;
}

std::uint8_t to_byte(double v) {
    return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
}

enum class PixelClass { kIdentical, kWithin, kForgiven, kFailed };

Rgb8 heat_colour(PixelClass cls, int d_max, int threshold_bound, const std::uint8_t* ref) {
    switch (cls) {
        case PixelClass::kIdentical: {
            // Rec. 709 luma in integers, at a quarter of its brightness: context, not signal.
            const int luma = (54 * ref[0] + 183 * ref[1] + 19 * ref[2]) / 256;
            const auto g = static_cast<std::uint8_t>(luma / 4);
            return {g, g, g};
        }
        case PixelClass::kWithin: {
            const double t = threshold_bound > 0 ? double(d_max) / double(threshold_bound) : 1.0;
            return {0, 0, to_byte((96.0 + 159.0 * t) / 255.0)};
        }
        case PixelClass::kForgiven: return {0, 200, 0};
        case PixelClass::kFailed: {
            const double lo = double(std::max(threshold_bound, 0));
            const double t = lo >= 255.0 ? 1.0 : (double(d_max) - lo) / (255.0 - lo);
            return {255, to_byte(std::min(1.0, 2.0 * t)), to_byte(std::max(0.0, 2.0 * t - 1.0))};
        }
    }
    return {0, 0, 0};
}

}  // namespace

Result<CompareResult> compare_images(const Image8& reference, const Image8& candidate,
                                     const CompareOptions& options, const RunControl* control) {
    if (reference.width != candidate.width || reference.height != candidate.height) {
        return fail(ErrorCode::kInvalidArgument,
                    "the candidate is " + std::to_string(candidate.width) + "x" +
                        std::to_string(candidate.height) + " but the reference is " +
                        std::to_string(reference.width) + "x" + std::to_string(reference.height));
    }
    SHADELAB_DCHECK(reference.rgb.size() == candidate.rgb.size());

    CompareResult out;
    out.width = reference.width;
    out.height = reference.height;
    out.diff = Image8(reference.width, reference.height);

    const int threshold_bound = byte_bound(options.threshold);
    const int hard_bound = byte_bound(options.hard_fail);
    // The heat colours of a pixel within the threshold and of a failed one depend only on its
    // largest channel difference: computed once per difference, not once per pixel.
    std::array<Rgb8, 256> within_colour{}, failed_colour{};
    for (int d = 0; d <= 255; ++d) {
        within_colour[d] = heat_colour(PixelClass::kWithin, d, threshold_bound, nullptr);
        failed_colour[d] = heat_colour(PixelClass::kFailed, d, threshold_bound, nullptr);
    }
    std::uint64_t sum = 0, sum_sq = 0;
    int max_d = 0;
    // Counters and pointers in locals: the heat map's byte stores may alias any memory, so
    // members of `out` or the images' vectors would be reloaded and stored at every pixel.
    std::int64_t failed = 0, forgiven_count = 0;
    bool hard_failed = false;
    int max_x = -1, max_y = -1;
    const std::uint8_t* const ref_px = reference.rgb.data();
    const std::uint8_t* const cand_px = candidate.rgb.data();
    std::uint8_t* const heat_px = out.diff.rgb.data();
    const bool tolerance = options.aliasing_tolerance;

    for (int y = 0; y < reference.height; ++y) {
        if (control && control->canceled()) return fail(ErrorCode::kCanceled, "canceled");
        for (int x = 0; x < reference.width; ++x) {
            // Per-channel differences, accumulated for the error figures.
            const std::size_t i = reference.index(x, y);
            const std::uint8_t* r = ref_px + i;
            const std::uint8_t* c = cand_px + i;
            int d_max = 0;
            for (int ch = 0; ch < 3; ++ch) {
                const int d = std::abs(int(r[ch]) - int(c[ch]));
                sum += static_cast<std::uint64_t>(d);
                sum_sq += static_cast<std::uint64_t>(d * d);
                d_max = std::max(d_max, d);
            }
            if (d_max > max_d) {
                max_d = d_max;
                max_x = x;
                max_y = y;
            }

            // The pixel's verdict: over the threshold, over the hard bound, or forgiven.
            bool over = d_max > threshold_bound;
            bool hard = d_max > hard_bound;
            bool forgiven = false;
            if (tolerance && (over || hard)) {
                // A pixel within threshold matches itself (the centre is in its neighbourhood).
                if (!over || neighbour_matches(reference, x, y, c, threshold_bound)) {
                    forgiven = over;
                    over = hard = false;
                }
            }
            if (over) ++failed;
            if (forgiven) ++forgiven_count;
            if (hard) hard_failed = true;

            const Rgb8 colour = d_max == 0 ? heat_colour(PixelClass::kIdentical, 0, 0, r)
                                : forgiven ? heat_colour(PixelClass::kForgiven, 0, 0, r)
                                : over     ? failed_colour[d_max]
                                           : within_colour[d_max];
            std::uint8_t* heat = heat_px + i;
            heat[0] = colour[0];
            heat[1] = colour[1];
            heat[2] = colour[2];
        }
    }
    out.pixels_failed = failed;
    out.pixels_forgiven = forgiven_count;
    out.hard_failed = hard_failed;
    out.max_x = max_x;
    out.max_y = max_y;

    // Figures on the 0..1 scale over three channels of every pixel.
    const double pixels = double(reference.width) * double(reference.height);
    const double samples = 3.0 * pixels;
    if (pixels > 0) {
        out.max_error = double(max_d) / 255.0;
        out.mean_error = double(sum) / 255.0 / samples;
        out.rmse = std::sqrt(double(sum_sq) / samples) / 255.0;
        if (out.rmse > 0.0) out.psnr = 20.0 * std::log10(1.0 / out.rmse);
        out.percent_failed = 100.0 * double(out.pixels_failed) / pixels;
    }
    // The verdict reads the reported percentage, so the figures and the verdict never disagree.
    out.pass = !(out.percent_failed > options.fail_percent) && !out.hard_failed;
    return out;
}

}  // namespace shadelab::core
