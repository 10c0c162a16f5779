#pragma once
/// \file
/// A whole POST /v1/fill as core values: shapes filled by parity or seed fill on a background,
/// or seed fills on an uploaded raster, optionally pictured by fill order. api/fill maps the JSON
/// to a FillScene; the renderer and the grader can build one directly.

#include <cstdint>
#include <glm/vec2.hpp>
#include <optional>
#include <vector>

#include "core/common/result.h"
#include "core/common/run_control.h"
#include "core/image/image.h"
#include "core/raster/parity_fill.h"
#include "core/raster/seed_fill.h"

namespace shadelab::core {

enum class FillAlgorithm { kParity, kSeed };
/// Seed fill regions (the v1 API): kBoundary repaints up to the boundary, kInterior repaints the
/// seed's connected colour.
enum class FillRegion { kBoundary, kInterior };

/// One shape: contours (holes and self-intersections by even-odd), its fill colour, outline
/// colour (parity: drawn only when given; seed: default black) and seed pixel (seed fill only;
/// chosen by interior_seed() when absent).
struct FillShape {
    std::vector<Contour> contours;
    Rgb8 color{0, 0, 0};
    std::optional<Rgb8> outline;
    std::optional<glm::ivec2> seed;
};

struct FillScene {
    int width = 0;  ///< canvas size (the image's when `image` is set)
    int height = 0;
    Rgb8 background{255, 255, 255};
    FillAlgorithm algorithm = FillAlgorithm::kParity;
    SeedFillOptions seed_options;
    FillRegion region = FillRegion::kBoundary;
    std::vector<FillShape> shapes;  ///< drawn in order, later on top
    /// When set, seed fills run on this raster at `seeds` instead of drawing shapes.
    std::optional<Image8> image;
    std::vector<glm::ivec2> seeds;
    Rgb8 fill_color{255, 0, 0};
    Rgb8 boundary_color{0, 0, 0};
    /// Colour each filled pixel by when it was filled (order_ramp) instead of its fill colour.
    bool visualize_order = false;
};

struct FillSceneStats {
    std::int64_t pixels_filled = 0;  ///< repaints (a pixel filled by two shapes counts twice)
    std::int64_t spans = 0;
    std::int64_t edges = 0;            ///< parity: non-horizontal edges
    std::int64_t pushes = 0;           ///< seed: stack pushes
    std::int64_t largest_stack = 0;    ///< seed: the largest stack of any one fill
    std::int64_t seeds_chosen = 0;     ///< shapes whose seed the service picked
    std::int64_t shapes_unfilled = 0;  ///< seed: shapes with no interior pixel (outline only)
    std::int64_t seeds_skipped = 0;    ///< image seeds inside an area an earlier seed filled
};

/// Watches a whole scene for teaching (`visualize: "steps"`): which shape or image seed is being
/// filled, then that fill's rows (parity) or stack (seed) through the base observers.
class FillObserver : public ScanlineObserver, public SeedFillObserver {
  public:
    /// Shape `index` (shapes) or image seed `index` (seeds) starts. `seed` is the seed pixel used
    /// (given or chosen); nullopt in parity mode and for a shape with no interior pixel. An image
    /// seed that an earlier seed already repainted begins and records nothing.
    virtual void begin(std::size_t index, std::optional<glm::ivec2> seed) = 0;
};

/// Runs the scene. Preconditions (api validates them): canvas size within the caller's limits;
/// given seeds on the canvas, and in boundary mode not on a boundary pixel. Shapes in seed mode
/// are drawn one after another: its outline (sealing_outline of the connectivity), then the
/// fill; in boundary mode the region is bounded by this shape's outline only, in interior mode it
/// is the seed's colour on the canvas as it is at that moment. Seeds on an image all work on the
/// uploaded pixels (so their order does not matter) and paint `fill_color`.
/// `observer` (may be null) sees every step of every fill. Errors: kCanceled (polled per shape,
/// per seed and inside fills).
Result<FillSceneStats> fill_scene(const FillScene& scene, Image8& out, RunControl* control,
                                  FillObserver* observer = nullptr);

/// The order colour ramp, t in [0, 1]: blue, cyan, green, yellow, red (first to last filled).
Rgb8 order_ramp(double t) noexcept;

}  // namespace shadelab::core
