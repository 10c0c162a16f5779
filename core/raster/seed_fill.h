#pragma once
/// \file
/// Seed fill ("контроль связности"): repaint the connected component of a seed pixel through
/// 4- or 8-neighbours, on a RegionMask (open / blocked / filled cells). Two algorithms with
/// identical pixel sets: the lecture's pixel stack and the span (scanline) fill, the fast default.

#include <cstdint>
#include <glm/vec2.hpp>
#include <vector>

#include "core/common/result.h"
#include "core/common/run_control.h"
#include "core/raster/connectivity.h"
#include "core/raster/region_mask.h"

namespace shadelab::core {

enum class SeedFillMethod {
    kPixelStack,  ///< the lecture's algorithm: a stack of single pixels
    kSpan,        ///< scanline fill: a stack of seeds, each filling a whole run of a row
};

struct SeedFillOptions {
    Connectivity connectivity = Connectivity::k4;
    SeedFillMethod method = SeedFillMethod::kSpan;
};

/// What a seed fill did.
struct SeedFillStats {
    std::int64_t pixels = 0;         ///< pixels repainted
    std::int64_t spans = 0;          ///< runs filled (span fill); 0 for the pixel stack
    std::int64_t pushes = 0;         ///< entries pushed on the stack
    std::int64_t largest_stack = 0;  ///< most entries on the stack at once
};

/// Watches a seed fill's stack, for teaching (the steps `visualize: "steps"` answers). Pixels are
/// indices y * width + x. Replaying push/pop on a stack gives its contents at every step.
class SeedFillObserver {
  public:
    virtual ~SeedFillObserver() = default;
    /// `pixel` went on the stack (the seed first).
    virtual void push(std::uint32_t pixel) = 0;
    /// `pixel` was taken off the stack.
    virtual void pop(std::uint32_t pixel) = 0;
    /// Pixels [first, end) of one row were repainted because of the last pop (the pixel stack:
    /// one pixel; the span fill: the popped pixel's run). Not called when the popped pixel was
    /// already repainted (pushed twice) or, for the span fill, is no longer open.
    virtual void repaint(std::uint32_t first, std::uint32_t end) = 0;
};

/// Fills the component of `seed` among the kOpen cells of `region`, turning them to kFilled.
/// Cells already kFilled (an earlier fill) are neither entered nor passed through. When `order`
/// is given, the index (y * width + x) of every repainted pixel is appended in the order it was
/// repainted. Polls `control` (may be null) every 64 Ki pixels. `observer` (may be null) sees
/// every push, pop and repaint.
/// Memory: the stack holds 4-byte entries; the pixel stack may push a pixel once per filled
/// neighbour (at most connectivity x pixels entries), the span fill one entry per run touched.
/// Errors: kInvalidArgument when the seed is outside the mask or not kOpen, or the mask has
/// 2^32 pixels or more; kCanceled when `control` asked to stop (the mask is then partly filled).
Result<SeedFillStats> seed_fill(RegionMask& region, glm::ivec2 seed, const SeedFillOptions& options,
                                RunControl* control = nullptr,
                                std::vector<std::uint32_t>* order = nullptr,
                                SeedFillObserver* observer = nullptr);

/// `region: "interior"` straight on an image (no mask to build): fills the component of `seed`
/// among the pixels of exactly the seed's colour in `image` that are not kFilled in `taken`
/// (same size as the image), marking them kFilled there. Seeds filled one after another on the
/// same `taken` never refill a pixel. Errors as seed_fill (kInvalidArgument also when the seed is
/// already taken or the sizes differ).
Result<SeedFillStats> seed_fill_colour(const Image8& image, RegionMask& taken, glm::ivec2 seed,
                                       const SeedFillOptions& options,
                                       RunControl* control = nullptr,
                                       std::vector<std::uint32_t>* order = nullptr,
                                       SeedFillObserver* observer = nullptr);

}  // namespace shadelab::core
