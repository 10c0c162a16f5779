/// \file
/// Parity fill ("контроль четности"): for each scanline through pixel centres, compute the x of
/// every edge crossing, sort them, and fill between pairs (1st–2nd, 3rd–4th, ...). A point is
/// inside when a ray from it crosses the boundary an odd number of times (the even-odd rule), so
/// holes and self-intersections need no special case: all contours' edges are simply pooled.
///
/// Built as the classic scan converter (Foley et al., "Computer Graphics: Principles and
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
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory_resource>

namespace shadelab::core {
namespace {

/// An edge of the table, stored top end first.
struct Edge {
    double x0, y0;   ///< upper end (smaller y)
    double dx, dy;   ///< x1 - x0, y1 - y0 (dy > 0)
    double yk, dyk;  ///< y of the edge's vertex k and (y of vertex k+1) - yk, for EdgeCrossing::t
    int row_first;   ///< first scanline crossed (clipped to the canvas)
    int row_end;     ///< one past the last scanline crossed (clipped)
    std::uint32_t id;
};

/// An active edge with its crossing on the current scanline.
struct Active {
    double x;
    const Edge* edge;
};

/// The smallest integer n with n + 0.5 >= v, clamped to [lo, hi]. Decided by the exact
/// comparison with n + 0.5 (exact in double for the coordinates we see) rather than trusting
/// ceil(v - 0.5), whose subtraction can round.
int first_centre_at_or_after(double v, int lo, int hi) {
    if (!(v > static_cast<double>(lo) - 0.5)) return lo;  // also catches -inf
    if (v > static_cast<double>(hi) + 0.5) return hi;
    int n = static_cast<int>(std::ceil(v - 0.5));
    while (n > lo && static_cast<double>(n - 1) + 0.5 >= v) --n;
    while (n < hi && static_cast<double>(n) + 0.5 < v) ++n;
    return std::clamp(n, lo, hi);
}

bool finite(const glm::dvec2& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

/// Build the edge table: non-horizontal edges crossing at least one canvas row, sorted by first
/// row (ties by edge number, so the walk is deterministic).
std::pmr::vector<Edge> build_edge_table(std::span<const Contour> contours, int height,
                                        std::pmr::memory_resource* memory) {
    std::pmr::vector<Edge> edges(memory);
    std::size_t total = 0;
    for (const Contour& c : contours) total += c.size();
    edges.reserve(total);
    std::uint32_t base = 0;
    for (const Contour& c : contours) {
        const std::size_t n = c.size();
        for (std::size_t k = 0; k < n; ++k) {
            const glm::dvec2 a = c[k];
            const glm::dvec2 b = c[(k + 1) % n];
            const auto id = base + static_cast<std::uint32_t>(k);
            // Horizontal edges never cross a scanline; non-finite ones have no meaning.
            if (a.y == b.y || !finite(a) || !finite(b)) continue;
            const glm::dvec2 top = a.y < b.y ? a : b;
            const glm::dvec2 bottom = a.y < b.y ? b : a;
            // Rows j with top.y <= j + 0.5 < bottom.y.
            const int first = first_centre_at_or_after(top.y, 0, height);
            const int end = first_centre_at_or_after(bottom.y, 0, height);
            if (first >= end) continue;
            edges.push_back(Edge{top.x, top.y, bottom.x - top.x, bottom.y - top.y, a.y, b.y - a.y,
                                 first, end, id});
        }
        base += static_cast<std::uint32_t>(n);
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& l, const Edge& r) {
        return l.row_first != r.row_first ? l.row_first < r.row_first : l.id < r.id;
    });
    return edges;
}

/// No observer: the fills' own path.
struct NoRowHook {
    void operator()(int, std::span<const Active>) const {}
};

/// Walks the scanlines and calls emit(y, x0, x1, left, right) for every non-empty clipped span,
/// where left/right are the Active entries bounding it, after on_row(y, sorted active edges).
template <class Emit, class OnRow = NoRowHook>
ParityStats walk(std::span<const Contour> contours, int width, int height, Emit&& emit,
                 OnRow&& on_row = {}) {
    ParityStats stats;
    if (width <= 0 || height <= 0) return stats;
    // Small polygons (most calls: a renderer's triangles) keep their tables on the stack.
    std::array<std::byte, 4096> buffer;
    std::pmr::monotonic_buffer_resource memory(buffer.data(), buffer.size());
    const std::pmr::vector<Edge> table = build_edge_table(contours, height, &memory);
    stats.edges = static_cast<std::int64_t>(table.size());
    std::pmr::vector<Active> ael(&memory);
    ael.reserve(std::min<std::size_t>(table.size(), 64));
    int next_end = std::numeric_limits<int>::max();  // the first row an active edge ends at
    std::size_t next = 0;                            // next edge of the table to activate
    int row = table.empty() ? height : table.front().row_first;
    while (row < height) {
        // Update the active edge list: drop edges that ended, add edges that start here.
        if (next_end <= row) {
            std::erase_if(ael, [row](const Active& a) { return a.edge->row_end <= row; });
            next_end = std::numeric_limits<int>::max();
            for (const Active& a : ael) next_end = std::min(next_end, a.edge->row_end);
        }
        while (next < table.size() && table[next].row_first == row) {
            ael.push_back(Active{0.0, &table[next]});
            next_end = std::min(next_end, table[next].row_end);
            ++next;
        }
        if (ael.empty()) {
            // Nothing crosses this row: jump to the next edge's first row.
            if (next == table.size()) break;
            row = table[next].row_first;
            continue;
        }
        // Crossings, evaluated as written in the v1 API.
        const double y = static_cast<double>(row) + 0.5;
        for (Active& a : ael) {
            const Edge& e = *a.edge;
            a.x = e.x0 + (y - e.y0) * e.dx / e.dy;
        }
        // Insertion sort by (x, edge id): nearly sorted from the previous row.
        for (std::size_t i = 1; i < ael.size(); ++i) {
            const Active v = ael[i];
            std::size_t k = i;
            while (k > 0 && (ael[k - 1].x > v.x ||
                             (ael[k - 1].x == v.x && ael[k - 1].edge->id > v.edge->id))) {
                ael[k] = ael[k - 1];
                --k;
            }
            ael[k] = v;
        }
        on_row(row, std::span<const Active>(ael));
        // Fill between pairs: centres with xl <= i + 0.5 < xr, clipped to [0, width).
        for (std::size_t i = 0; i + 1 < ael.size(); i += 2) {
            const int x0 = first_centre_at_or_after(ael[i].x, 0, width);
            const int x1 = first_centre_at_or_after(ael[i + 1].x, 0, width);
            if (x0 < x1) {
                emit(row, x0, x1, ael[i], ael[i + 1]);
                ++stats.spans;
                stats.pixels += x1 - x0;
            }
        }
        ++row;
    }
    return stats;
}

EdgeCrossing crossing(const Active& a, int row) {
    const double y = static_cast<double>(row) + 0.5;
    const Edge& e = *a.edge;
    return EdgeCrossing{a.x, e.id, (y - e.yk) / e.dyk};
}

}  // namespace

ParityStats parity_fill(std::span<const Contour> contours, int width, int height, SpanSink& sink,
                        ScanlineObserver& observer) {
    std::vector<EdgeCrossing> crossings;
    return walk(
        contours, width, height,
        [&](int y, int x0, int x1, const Active& l, const Active& r) {
            sink.span(y, x0, x1);
            observer.span(y, x0, x1, crossing(l, y), crossing(r, y));
        },
        [&](int y, std::span<const Active> ael) {
            crossings.clear();
            for (const Active& a : ael) crossings.push_back(crossing(a, y));
            observer.row(y, crossings);
        });
}

ParityStats parity_fill(std::span<const Contour> contours, int width, int height, SpanSink& sink) {
    return walk(
        contours, width, height,
        [&sink](int y, int x0, int x1, const Active&, const Active&) { sink.span(y, x0, x1); });
}

ParityStats parity_fill(std::span<const Contour> contours, int width, int height,
                        CrossingSink& sink) {
    return walk(contours, width, height,
                [&sink](int y, int x0, int x1, const Active& l, const Active& r) {
                    sink.span(y, x0, x1, crossing(l, y), crossing(r, y));
                });
}

}  // namespace shadelab::core
