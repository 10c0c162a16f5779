#pragma once
/// \file
/// `visualize: "steps"` of POST /v1/fill: the fill's own work as JSON, recorded through the core
/// observers (core::FillObserver) while the real fill runs, so a page can replay what the engine
/// did. Parity: every scanline with active edges, its crossings in the order they were paired
/// (with the edge crossed and the running parity count) and the spans filled. Seed: every stack
/// operation (push, pop) and every repaint, in order, for the pixel stack and the span fill.
///
/// The document (keys as written; a fill per shape, or per image seed):
///
///     {"algorithm": "parity", "width", "height",
///      "fills": [{"shape": 0,
///                 "edges": [{"edge": 0, "contour": 0, "from": [x, y], "to": [x, y]}, ...],
///                 "rows": [{"y": 7, "scanline": 7.5,
///                           "crossings": [{"x": 4.25, "edge": 2, "count": 1}, ...],
///                           "spans": [{"x0": 5, "x1": 9, "left": 0, "right": 1}, ...]}, ...]}],
///      "events": 123, "stats": {...}}
///
///     {"algorithm": "seed", "seed_method": "stack", "connectivity": 4, "region": "boundary",
///      "width", "height",
///      "fills": [{"shape": 0, "seed": [x, y],
///                 "steps": [{"pop": null, "push": [[x, y]], "stack_size": 1},
///                           {"pop": [x, y], "repaint": {"y": 3, "x0": 4, "x1": 5},
///                            "push": [[x, y], ...], "stack_size": 4}, ...]}],
///      "events": 456, "stats": {...}}
///
/// A crossing's `count` is its 1-based rank in the row: odd means inside after it. A span's
/// `left`/`right` index the row's crossings that bound it. A seed step is one pop, the repaint it
/// caused (null when the popped pixel was already repainted, or no longer open for the span
/// fill) and the pushes that followed, in push order; the stack after a step is the stack before
/// it minus the popped top plus `push`, and `stack_size` is its size (so a client replays the
/// stack's contents exactly). The first step is the seed's push (pop null). With an image, fills
/// are per seed (`"seed_index"` instead of `"shape"`); a seed already repainted by an earlier one
/// has no steps.

#include <cstdint>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/raster/fill_scene.h"

namespace shadelab::api {

/// The canvas of a steps request: width * height at most this (413 past it, checked before the
/// fill runs).
inline constexpr std::int64_t kStepsMaxPixels = 65'536;
/// Recorded events (edges, crossings, spans, pushes, pops): at most this many (413 past it, after
/// the fill: the size of the record is known only then; the canvas bound keeps that run short).
inline constexpr std::int64_t kStepsMaxEvents = 200'000;

/// Records the steps of one fill_scene run.
class StepsRecorder final : public core::FillObserver {
  public:
    explicit StepsRecorder(const core::FillScene& scene) : scene_(scene) {}

    void begin(std::size_t index, std::optional<glm::ivec2> seed) override;
    void row(int y, std::span<const core::EdgeCrossing> crossings) override;
    void span(int y, int x0, int x1, const core::EdgeCrossing& left,
              const core::EdgeCrossing& right) override;
    void push(std::uint32_t pixel) override;
    void pop(std::uint32_t pixel) override;
    void repaint(std::uint32_t first, std::uint32_t end) override;

    /// True when the record passed kStepsMaxEvents (it stopped growing there).
    [[nodiscard]] bool overflowed() const { return events_ > kStepsMaxEvents; }
    [[nodiscard]] std::int64_t events() const { return events_; }
    /// The document, with `stats` (the image answer's stats) under "stats".
    [[nodiscard]] nlohmann::json document(nlohmann::json stats) const;

  private:
    struct Crossing {
        double x;
        std::uint32_t edge;
    };
    struct Span {
        int x0, x1;
        std::uint32_t left, right;  ///< indices into the row's crossings
    };
    struct Row {
        int y;
        std::vector<Crossing> crossings;
        std::vector<Span> spans;
    };
    struct Step {
        std::int64_t pop = -1;  ///< pixel index, -1 for the seed's push
        std::int64_t repaint_first = -1, repaint_end = -1;
        std::vector<std::uint32_t> pushes;
        std::size_t stack_size = 0;
    };
    struct Fill {
        std::size_t index = 0;
        std::optional<glm::ivec2> seed;
        std::vector<Row> rows;
        std::vector<Step> steps;
    };
    /// Counts one event; false once the budget is spent (the event is then not recorded).
    bool count(std::int64_t n = 1);

    const core::FillScene& scene_;
    std::vector<Fill> fills_;
    std::size_t stack_size_ = 0;
    std::int64_t events_ = 0;
};

}  // namespace shadelab::api
