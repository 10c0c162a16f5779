#pragma once
/// \file
/// Parity fill ("контроль четности", the even-odd rule) as a scan converter: an edge table and an
/// active edge list walked scanline by scanline, spans emitted to a sink. Conventions: README.md
/// beside this file. The renderer fills faces through the CrossingSink overload, which also says
/// which edges bound each span so attributes can be interpolated along them.

#include <cstdint>
#include <glm/vec2.hpp>
#include <span>
#include <vector>

#include "core/raster/span_sink.h"

namespace shadelab::core {

/// A closed polygon: the last vertex joins the first. Coordinates in pixels (y down).
using Contour = std::vector<glm::dvec2>;

/// Where scanline y = j + 0.5 crosses an edge. Edges are numbered contour by contour in input
/// order: edge k of a contour with n vertices joins its vertex k to vertex (k + 1) % n, and its
/// global number is k plus the vertex counts of the contours before it. `t` is the position on
/// the edge, 0 at vertex k and 1 at vertex k + 1, so an attribute a interpolates as
/// a[k] + t * (a[k+1] - a[k]).
struct EdgeCrossing {
    double x = 0;
    std::uint32_t edge = 0;
    double t = 0;
};

/// Receives the spans of a parity fill together with the crossings bounding them.
class CrossingSink {
  public:
    virtual ~CrossingSink() = default;
    /// Pixels [x0, x1) of row y (clipped to the canvas, x0 < x1) lie between `left` and `right`.
    virtual void span(int y, int x0, int x1, const EdgeCrossing& left,
                      const EdgeCrossing& right) = 0;
};

/// Watches the scanline walk of a parity fill, for teaching (the steps `visualize: "steps"`
/// answers): each row's crossings as the fill paired them, then the row's spans (CrossingSink).
class ScanlineObserver : public CrossingSink {
  public:
    /// Row y = `y` + 0.5 crosses the edges at `crossings`, sorted by (x, edge) as the fill pairs
    /// them (1st-2nd, 3rd-4th, ...), unclipped. Called for every row with at least one active
    /// edge, in increasing y, before the row's spans.
    virtual void row(int y, std::span<const EdgeCrossing> crossings) = 0;
};

/// What a fill did.
struct ParityStats {
    std::int64_t spans = 0;
    std::int64_t pixels = 0;
    std::int64_t edges = 0;  ///< non-horizontal edges in the edge table
};

/// Fills, by the even-odd rule over all `contours` together, the pixels of a width x height canvas
/// whose centres are inside. Degenerate input (fewer than 3 vertices, zero-height edges,
/// duplicates) fills what the rule says, usually nothing. Cost O(E log E + crossings + spans).
ParityStats parity_fill(std::span<const Contour> contours, int width, int height, SpanSink& sink);
/// The same spans, with their bounding crossings.
ParityStats parity_fill(std::span<const Contour> contours, int width, int height,
                        CrossingSink& sink);
/// The spans to `sink`, and every row's crossings and spans to `observer` too.
ParityStats parity_fill(std::span<const Contour> contours, int width, int height, SpanSink& sink,
                        ScanlineObserver& observer);

}  // namespace shadelab::core
