#pragma once
/// \file
/// The parity rule's scan conversion, written once: the edge setup, the crossing formula, the
/// order of a row's crossings and the walk of a row range. The parity fill of core/raster
/// (parity_fill.cpp) and the renderer's rows (core/render: every face's band, the seed-filled
/// faces' crossings, and the setup of the four-lane triangle walk) all use it, so the rule that
/// must agree bit for bit between them exists once. Conventions: README.md beside this file.
///
/// - An edge from vertex a to vertex b is set up top end first (x0, y0 the end of smaller y,
///   dx = x1 − x0, dy = y1 − y0 > 0) and crosses the rows j with y0 <= j + 0.5 < y1, clipped to
///   the canvas: [first, end) with first = first_centre_at_or_after(y0, 0, height), end the same
///   of y1. Horizontal edges, edges with a coordinate that is not finite and edges crossing no
///   row of the canvas are dropped.
/// - Row j crosses it at x = x0 + (y − y0)·dx / dy with y = j + 0.5, evaluated as written (core is
///   compiled with -ffp-contract=off), and at t = (y − yk) / dyk along it from vertex a (yk = a.y,
///   dyk = b.y − a.y), for interpolating attributes a[k] + t·(a[k+1] − a[k]).
/// - A row's crossings are ordered by (x, edge number) and paired 1st–2nd, 3rd–4th, ...; a pair
///   (xl, xr) covers the centres xl <= i + 0.5 < xr, clipped to [0, width).
///
/// The walker keeps an active edge list (Foley et al., "Computer Graphics: Principles and
/// Practice", 3.6): edges sorted by first row enter it on their first row and leave it at their
/// end row, and each row's crossings are insertion-sorted (nearly sorted from the row before).
/// It walks a row range, so the renderer draws a face band by band with the same walk.
///
/// Everything here is inline and every helper is always inlined, so the one source file compiled
/// for AVX2 (core/render/render_avx2.cpp) can share the setup without an out-of-line copy
/// compiled for AVX2 standing in for the baseline one.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>

#include "core/shading/lanes.h"

namespace shadelab::core {

/// The smallest integer n with n + 0.5 >= v, clamped to [lo, hi] (NaN and −∞ give lo). Decided
/// by the exact comparison with n + 0.5 (exact in double for |n| < 2^51), so the result does not
/// depend on how the first guess was rounded.
[[gnu::always_inline]] inline int first_centre_at_or_after(double v, int lo, int hi) {
    if (!(v > static_cast<double>(lo) - 0.5)) return lo;
    if (v > static_cast<double>(hi) + 0.5) return hi;
    // A first guess at ceil(v − 0.5) by truncation (std::ceil is a library call without SSE4.1)
    // rounded up without a branch (whether a crossing's fraction is above or below .5 is a coin
    // toss: a mispredicted branch per crossing cost more than the rest); then settled exactly.
    const double t = v - 0.5;  // in (lo − 1, hi]
    int n = static_cast<int>(t);
    n += static_cast<int>(static_cast<double>(n) < t);
    double c = static_cast<double>(n);  // n, exact
    while (n > lo && (c - 1.0) + 0.5 >= v) {
        --n;
        c -= 1.0;
    }
    while (n < hi && c + 0.5 < v) {
        ++n;
        c += 1.0;
    }
    return std::clamp(n, lo, hi);
}

/// first_centre_at_or_after of both lanes of v, the same two ints: the first guess for both in
/// two lanes (v − 0.5 truncated, rounded up where below), kept where it is already settled (v in
/// (lo − 0.5, hi + 0.5] and neither correction step of the scalar function would move it);
/// otherwise (NaN, off the canvas, a guess off by one) both lanes by the scalar function.
[[gnu::always_inline]] inline std::array<int, 2> first_centres_at_or_after(Lane2 v, int lo,
                                                                          int hi) {
    const Lane2 lo_edge = static_cast<double>(lo) - 0.5, hi_edge = static_cast<double>(hi) + 0.5;
    if (bits(mask_and(less(lo_edge, v), greater_equal(hi_edge, v))) == Lane2::kAll) {
        const Lane2 t = v - Lane2(0.5);  // in (lo − 1, hi]: truncation is exact
        std::array<int, 2> n = truncate(t);
        const int up = bits(less(Lane2(Double2{static_cast<double>(n[0]),
                                               static_cast<double>(n[1])}),
                                 t));
        n[0] += up & 1;
        n[1] += up >> 1;
        const Lane2 c(Double2{static_cast<double>(n[0]), static_cast<double>(n[1])});
        // Settled: (c − 1) + 0.5 < v (no step down) and c + 0.5 >= v (no step up).
        if (bits(mask_and(less((c - Lane2(1.0)) + Lane2(0.5), v),
                          greater_equal(c + Lane2(0.5), v))) == Lane2::kAll)
            return n;
    }
    return {first_centre_at_or_after(get(v, 0), lo, hi),
            first_centre_at_or_after(get(v, 1), lo, hi)};
}

/// An edge as the parity rule walks it.
struct ScanEdge {
    double x0, y0;   ///< upper end (smaller y)
    double dx, dy;   ///< x1 − x0, y1 − y0 (dy > 0 on a kept edge)
    double yk, dyk;  ///< y of the edge's vertex a and b.y − a.y, for crossing_t
    int first, end;  ///< rows [first, end) it crosses, clipped to the canvas
    std::uint32_t id;
};

/// The edge from a = (ax, ay) to b = (bx, by), numbered `id`; row_a / row_b are
/// first_centre_at_or_after(ay / by, 0, height) (a renderer computes them once per vertex).
/// No test: a horizontal edge gets first == end; see keep_edge.
[[gnu::always_inline]] inline ScanEdge scan_edge(double ax, double ay, double bx, double by,
                                                 int row_a, int row_b, std::uint32_t id) {
    const bool down = ay < by;
    const double tx = down ? ax : bx, ty = down ? ay : by;
    const double ux = down ? bx : ax, uy = down ? by : ay;
    return ScanEdge{tx, ty, ux - tx, uy - ty, ay, by - ay, down ? row_a : row_b,
                    down ? row_b : row_a, id};
}

/// Whether the parity rule walks the edge from (ax, ay) to (bx, by) at all: not horizontal,
/// finite, and crossing at least one row of the canvas (e from scan_edge).
[[gnu::always_inline]] inline bool keep_edge(double ax, double ay, double bx, double by,
                                             const ScanEdge& e) {
    return ay != by && std::isfinite(ax) && std::isfinite(ay) && std::isfinite(bx) &&
           std::isfinite(by) && e.first < e.end;
}

/// Writes to `out` the kept edges of a closed polygon of n vertices and returns the end of
/// what it wrote (room for n): edge k joins vertex k to vertex k + 1 (n − 1 to 0) and is numbered
/// id_base + k. vertex(k) gives vertex k (anything with .x and .y), row(k) its
/// first_centre_at_or_after(y, 0, height).
template <class Vertex, class Row>
[[gnu::always_inline]] inline ScanEdge* polygon_edges(std::size_t n, Vertex&& vertex, Row&& row,
                                                      std::uint32_t id_base, ScanEdge* out) {
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t k1 = k + 1 == n ? 0 : k + 1;  // no division per edge
        const auto& a = vertex(k);
        const auto& b = vertex(k1);
        const ScanEdge e = scan_edge(a.x, a.y, b.x, b.y, row(k), row(k1),
                                     id_base + static_cast<std::uint32_t>(k));
        if (keep_edge(a.x, a.y, b.x, b.y, e)) *out++ = e;
    }
    return out;
}

/// Where row y = j + 0.5 crosses edge e: x0 + (y − y0)·dx / dy, as written.
[[gnu::always_inline]] inline double crossing_x(const ScanEdge& e, double y) {
    return e.x0 + (y - e.y0) * e.dx / e.dy;
}
/// The position of that crossing along the edge from its vertex a: (y − yk) / dyk.
[[gnu::always_inline]] inline double crossing_t(const ScanEdge& e, double y) {
    return (y - e.yk) / e.dyk;
}

/// Whether a crossing (xa, edge ida) comes after (xb, idb) in a row's order (x, then edge).
[[gnu::always_inline]] inline bool crosses_after(double xa, std::uint32_t ida, double xb,
                                                 std::uint32_t idb) {
    return xa > xb || (xa == xb && ida > idb);
}

/// An active edge on the current row: its crossing x and, where the walk was asked for it
/// (EdgeWalk::kParams), its t.
struct ActiveEdge {
    double x;
    double t;
    const ScanEdge* edge;
};

/// No observer of the rows: the fills' own path.
struct NoRowHook {
    [[gnu::always_inline]] void operator()(int, std::span<const ActiveEdge>) const {}
};

/// What a walk did.
struct WalkCounts {
    std::int64_t spans = 0;
    std::int64_t pixels = 0;
};

/// How a walk computes: kParams, the t of both crossings bounding each span (those handed to
/// emit); kPairs, a row with exactly two active edges computes both crossings (and with kParams
/// both t) in one two-lane division each (Lane2: each lane the one-edge expression, so the
/// same values, in fewer instructions).
struct EdgeWalk {
    bool params = false;
    bool pairs = false;
};

/// Sorts edges [begin, end) of a table by (first row, id) (insertion sort: faces are small).
[[gnu::always_inline]] inline void sort_by_first_row(ScanEdge* begin, ScanEdge* end) {
    for (ScanEdge* i = begin + (begin != end ? 1 : 0); i < end; ++i) {
        const ScanEdge v = *i;
        ScanEdge* k = i;
        while (k > begin && ((k - 1)->first > v.first ||
                             ((k - 1)->first == v.first && (k - 1)->id > v.id))) {
            *k = *(k - 1);
            --k;
        }
        *k = v;
    }
}

/// Walks rows [row_begin, row_end) of the parity fill of `edges` (kept edges, sorted by (first,
/// id): sort_by_first_row or std::sort) on a canvas `width` pixels wide: for each row with
/// active edges, on_row(row, crossings sorted as paired; unclipped, t not set), then
/// emit(row, x0, x1, left, right) for each pair's non-empty span [x0, x1) clipped to
/// [0, width). `active`: room for edges.size() entries.
template <EdgeWalk kWalk, class Emit, class OnRow = NoRowHook>
WalkCounts walk_edges(std::span<const ScanEdge> edges, int row_begin, int row_end, int width,
                      ActiveEdge* active, Emit&& emit, OnRow&& on_row = {}) {
    WalkCounts counts;
    std::size_t m = 0;                               // active edges
    int next_end = std::numeric_limits<int>::max();  // the first row an active edge ends at
    std::size_t next = 0;                            // next edge of the table to activate
    // Edges that began above the range and still cross its first row.
    while (next < edges.size() && edges[next].first < row_begin) {
        if (edges[next].end > row_begin) {
            active[m++] = ActiveEdge{0.0, 0.0, &edges[next]};
            next_end = std::min(next_end, edges[next].end);
        }
        ++next;
    }
    int row = row_begin;
    if (m == 0) row = next < edges.size() ? std::max(row_begin, edges[next].first) : row_end;
    while (row < row_end) {
        // Update the active edge list: drop edges that ended, add edges that start here.
        if (next_end <= row) {
            std::size_t kept = 0;
            next_end = std::numeric_limits<int>::max();
            for (std::size_t i = 0; i < m; ++i)
                if (active[i].edge->end > row) {
                    active[kept++] = active[i];
                    next_end = std::min(next_end, active[i].edge->end);
                }
            m = kept;
        }
        while (next < edges.size() && edges[next].first == row) {
            active[m++] = ActiveEdge{0.0, 0.0, &edges[next]};
            next_end = std::min(next_end, edges[next].end);
            ++next;
        }
        if (m == 0) {
            // Nothing crosses this row: jump to the next edge's first row.
            if (next == edges.size()) break;
            row = edges[next].first;
            continue;
        }
        const double y = static_cast<double>(row) + 0.5;
        if constexpr (kWalk.pairs) {
            if (m == 2) {
                // A run of rows crossed by the same two edges (a triangle's or a convex
                // polygon's rows between two vertices): walked without the list updates, the
                // edges' terms in registers, both crossings (and edge parameters) in one
                // two-lane division a row (each lane the one-edge expression: the same values),
                // the pair ordered per row as the sort below orders it.
                int stop = std::min(next_end, row_end);
                if (next < edges.size()) stop = std::min(stop, edges[next].first);
                const ScanEdge& a = *active[0].edge;
                const ScanEdge& b = *active[1].edge;
                const Lane2 x0s(Double2{a.x0, b.x0}), y0s(Double2{a.y0, b.y0});
                const Lane2 dxs(Double2{a.dx, b.dx}), dys(Double2{a.dy, b.dy});
                const Lane2 yks(Double2{a.yk, b.yk}), dyks(Double2{a.dyk, b.dyk});
                for (; row < stop; ++row) {
                    const Lane2 yy = static_cast<double>(row) + 0.5;
                    const Lane2 xs = x0s + (yy - y0s) * dxs / dys;
                    ActiveEdge ea{get(xs, 0), 0.0, &a}, eb{get(xs, 1), 0.0, &b};
                    if constexpr (kWalk.params) {
                        const Lane2 ts = (yy - yks) / dyks;
                        ea.t = get(ts, 0);
                        eb.t = get(ts, 1);
                    }
                    const bool swap = crosses_after(ea.x, a.id, eb.x, b.id);
                    const ActiveEdge& l = swap ? eb : ea;
                    const ActiveEdge& r = swap ? ea : eb;
                    if constexpr (!std::is_same_v<std::remove_cvref_t<OnRow>, NoRowHook>) {
                        const ActiveEdge pair[2] = {l, r};
                        on_row(row, std::span<const ActiveEdge>(pair, 2));
                    }
                    const auto [x0, x1] =
                        first_centres_at_or_after(Lane2(Double2{l.x, r.x}), 0, width);
                    if (x0 < x1) {
                        emit(row, x0, x1, l, r);
                        ++counts.spans;
                        counts.pixels += x1 - x0;
                    }
                }
                continue;
            }
        }
        for (std::size_t i = 0; i < m; ++i) active[i].x = crossing_x(*active[i].edge, y);
        // Insertion sort by (x, edge id): nearly sorted from the previous row.
        for (std::size_t i = 1; i < m; ++i) {
            const ActiveEdge v = active[i];
            std::size_t k = i;
            while (k > 0 && crosses_after(active[k - 1].x, active[k - 1].edge->id, v.x, v.edge->id)) {
                active[k] = active[k - 1];
                --k;
            }
            active[k] = v;
        }
        on_row(row, std::span<const ActiveEdge>(active, m));
        // Fill between pairs: centres with xl <= i + 0.5 < xr, clipped to [0, width).
        for (std::size_t i = 0; i + 1 < m; i += 2) {
            const int x0 = first_centre_at_or_after(active[i].x, 0, width);
            const int x1 = first_centre_at_or_after(active[i + 1].x, 0, width);
            if (x0 < x1) {
                if constexpr (kWalk.params) {
                    active[i].t = crossing_t(*active[i].edge, y);
                    active[i + 1].t = crossing_t(*active[i + 1].edge, y);
                }
                emit(row, x0, x1, active[i], active[i + 1]);
                ++counts.spans;
                counts.pixels += x1 - x0;
            }
        }
        ++row;
    }
    return counts;
}

}  // namespace shadelab::core
