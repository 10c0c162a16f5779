/// \file
/// Parity fill ("контроль четности"): for each scanline through pixel centres, compute the x of
/// every edge crossing, sort them, and fill between pairs (1st–2nd, 3rd–4th, ...). A point is
/// inside when a ray from it crosses the boundary an odd number of times (the even-odd rule), so
/// holes and self-intersections need no special case: all contours' edges are simply pooled.
///
/// The rule's edges, crossings and row walk are core/raster/edge_walker.h, shared with the
/// renderer. Built as the classic scan converter (Foley et al., "Computer Graphics: Principles and
/// Practice", 3.6 "Filling polygons"; the same shape as stb_truetype's and Skia's): an *edge
/// table* holds the non-horizontal edges sorted by their first scanline; an *active edge list*
/// (AEL) holds the edges crossing the current scanline, kept sorted by crossing x with an
/// insertion sort (crossings change order only where edges intersect, so the list is nearly
/// sorted row to row). Cost: O(E log E) to build, then O(active edges + spans) per row.
///
/// Conventions (README.md): pixel centres at (i + 0.5, j + 0.5); an edge counts on scanline y when
/// min(y0, y1) <= y < max(y0, y1) (half-open: top row in, bottom row out, horizontal edges never);
/// the crossing is x0 + (y - y0) * (x1 - x0) / (y1 - y0) with (x0, y0) the upper end, computed
/// exactly that way (no slope, no FMA) so an edge shared by two polygons crosses at the same x in
/// both and their fills neither overlap nor leave a gap.

#include "core/raster/parity_fill.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <memory_resource>

#include "core/raster/edge_walker.h"

namespace shadelab::core {
namespace {

/// Polygons of up to this many vertices in all keep their tables on the stack.
constexpr std::size_t kSmallPolygon = 32;

/// Builds the edge table (edge_walker.h: the kept edges, sorted by first row, ties by edge
/// number, so the walk is deterministic) and walks every row of the canvas.
template <EdgeWalk kWalk, class Emit, class OnRow = NoRowHook>
ParityStats walk(std::span<const Contour> contours, int width, int height, Emit&& emit,
                 OnRow&& on_row = {}) {
    ParityStats stats;
    if (width <= 0 || height <= 0) return stats;
    std::size_t total = 0;
    for (const Contour& c : contours) total += c.size();
    // The kept edges of every contour, numbered contour by contour, into `table`; `rows` (room
    // for every vertex) holds each vertex's first row, computed once for its two edges.
    const auto build = [&](ScanEdge* table, int* rows) {
        ScanEdge* end = table;
        std::uint32_t base = 0;
        for (const Contour& c : contours) {
            for (std::size_t k = 0; k < c.size(); ++k)
                rows[k] = first_centre_at_or_after(c[k].y, 0, height);
            end = polygon_edges(
                c.size(), [&c](std::size_t k) -> const glm::dvec2& { return c[k]; },
                [rows](std::size_t k) { return rows[k]; }, base, end);
            base += static_cast<std::uint32_t>(c.size());
        }
        return end;
    };
    const auto run = [&](std::span<const ScanEdge> table, ActiveEdge* active) {
        stats.edges = static_cast<std::int64_t>(table.size());
        const WalkCounts counts = walk_edges<kWalk>(table, 0, height, width, active, emit, on_row);
        stats.spans = counts.spans;
        stats.pixels = counts.pixels;
    };
    if (total <= kSmallPolygon) {
        // Most calls (a renderer's or a drawing's triangles): fixed arrays, an insertion sort.
        ScanEdge table[kSmallPolygon];
        ActiveEdge active[kSmallPolygon];
        int rows[kSmallPolygon];
        ScanEdge* end = build(table, rows);
        sort_by_first_row(table, end);
        run(std::span<const ScanEdge>(table, end), active);
        return stats;
    }
    std::pmr::monotonic_buffer_resource memory(
        total * (sizeof(ScanEdge) + sizeof(ActiveEdge) + sizeof(int)) + 64);
    std::pmr::vector<ScanEdge> table(total, &memory);
    std::pmr::vector<int> rows(total, &memory);
    table.resize(static_cast<std::size_t>(build(table.data(), rows.data()) - table.data()));
    std::sort(table.begin(), table.end(), [](const ScanEdge& l, const ScanEdge& r) {
        return l.first != r.first ? l.first < r.first : l.id < r.id;
    });
    std::pmr::vector<ActiveEdge> active(table.size(), &memory);
    run(table, active.data());
    return stats;
}

EdgeCrossing crossing(const ActiveEdge& a) { return EdgeCrossing{a.x, a.edge->id, a.t}; }

}  // namespace

ParityStats parity_fill(std::span<const Contour> contours, int width, int height, SpanSink& sink,
                        ScanlineObserver& observer) {
    std::vector<EdgeCrossing> crossings;
    return walk<EdgeWalk{.params = true, .pairs = true}>(
        contours, width, height,
        [&](int y, int x0, int x1, const ActiveEdge& l, const ActiveEdge& r) {
            sink.span(y, x0, x1);
            observer.span(y, x0, x1, crossing(l), crossing(r));
        },
        [&](int y, std::span<const ActiveEdge> row) {
            const double yc = static_cast<double>(y) + 0.5;
            crossings.clear();
            for (const ActiveEdge& a : row)
                crossings.push_back(EdgeCrossing{a.x, a.edge->id, crossing_t(*a.edge, yc)});
            observer.row(y, crossings);
        });
}

ParityStats parity_fill(std::span<const Contour> contours, int width, int height, SpanSink& sink) {
    return walk<EdgeWalk{.pairs = true}>(
        contours, width, height,
        [&sink](int y, int x0, int x1, const ActiveEdge&, const ActiveEdge&) {
            sink.span(y, x0, x1);
        });
}

ParityStats parity_fill(std::span<const Contour> contours, int width, int height,
                        CrossingSink& sink) {
    return walk<EdgeWalk{.params = true, .pairs = true}>(
        contours, width, height,
        [&sink](int y, int x0, int x1, const ActiveEdge& l, const ActiveEdge& r) {
            sink.span(y, x0, x1, crossing(l), crossing(r));
        });
}

}  // namespace shadelab::core
