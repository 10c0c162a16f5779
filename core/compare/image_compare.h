#pragma once
/// \file
/// Numerical comparison of a candidate image with a reference, as OpenImageIO's `idiff` does it
/// (ImageBufAlgo::compare): per-channel absolute differences on the 0..1 scale, their maximum,
/// mean and root mean square, PSNR, the pixels whose difference exceeds a threshold, and a
/// verdict that allows a percentage of failing pixels but no pixel beyond a hard bound. An
/// optional aliasing tolerance forgives edges that moved by one pixel; a heat map shows where
/// the images differ. This is what POST /v1/compare answers and what grading scripts rely on.

#include <cstdint>
#include <optional>

#include "core/common/check.h"
#include "core/common/result.h"
#include "core/common/run_control.h"
#include "core/image/image.h"

namespace shadelab::core {

/// The knobs of a comparison (the names and defaults of POST /v1/compare).
struct CompareOptions {
    /// A pixel fails when one of its R, G, B channels differs by more than this (0..1 scale).
    double threshold = 0.02;
    /// The verdict fails when more than this percentage (0..100) of the pixels fail.
    double fail_percent = 0.5;
    /// The verdict fails when any (not forgiven) pixel differs by more than this on a channel.
    double hard_fail = 0.5;
    /// When true, a candidate pixel also passes when some reference pixel of its 3x3
    /// neighbourhood (clipped to the image) is within `threshold` on every channel. This
    /// changes `pixels_failed`, `percent_failed` and the hard-fail test, not the error figures.
    bool aliasing_tolerance = false;
};

/// The figures of a comparison. Errors are on the 0..1 scale (a byte difference d is d / 255),
/// over R, G and B of every pixel.
struct CompareResult {
    int width = 0;
    int height = 0;
    double max_error = 0.0;   ///< the largest channel difference
    int max_x = -1;           ///< pixel of the first (row-major) largest difference; -1 when none
    int max_y = -1;
    double mean_error = 0.0;  ///< mean of |a - b| over all pixels and channels
    double rmse = 0.0;        ///< sqrt(mean of (a - b)^2) over all pixels and channels
    std::optional<double> psnr;  ///< 20 log10(1 / rmse); nullopt when rmse is 0 (identical)
    std::int64_t pixels_failed = 0;     ///< pixels over `threshold` (and not forgiven)
    double percent_failed = 0.0;        ///< 100 * pixels_failed / pixels
    std::int64_t pixels_forgiven = 0;   ///< over `threshold` but passed by aliasing tolerance
    bool hard_failed = false;           ///< some pixel not forgiven differs by more than hard_fail
    bool pass = true;                   ///< !(percent_failed > fail_percent) && !hard_failed
    /// The heat map, same size as the images (see compare_images for its colours).
    Image8 diff;
};

/// Compares `candidate` with `reference` pixel to pixel.
///
/// The heat map `diff` colours each pixel by its largest channel difference e:
///  - e == 0: the reference's luminance at a quarter of its brightness (grey context);
///  - 0 < e <= threshold: blue, brighter with e (a difference within tolerance);
///  - over threshold but forgiven by the aliasing tolerance: green;
///  - failed: red at the threshold rising through yellow to white at e == 1.
///
/// Deterministic (integer accumulation). Polls `control` (may be null) once per row for
/// cancellation; does not report progress. Errors: kInvalidArgument when the sizes differ,
/// kCanceled when canceled.
Result<CompareResult> compare_images(const Image8& reference, const Image8& candidate,
                                     const CompareOptions& options,
                                     const RunControl* control = nullptr);

}  // namespace shadelab::core
