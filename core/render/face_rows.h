#pragma once
/// \file
/// The parity fill of one small polygon restricted to a band of rows, without allocating: the
/// renderer's inner loop. It computes exactly what core/raster's parity_fill computes (the same
/// edges, the same half-open row ranges, the crossing x = x0 + (y − y0)·(x1 − x0)/(y1 − y0) with
/// (x0, y0) the upper end, pairs sorted by (x, edge), centres xl <= i + 0.5 < xr), so every face
/// gets the pixels and crossings of the v1 API's parity rule; a test compares the two span by span.
/// What it adds is the band: rows outside [y0, y1) are never visited, and the edge table is a
/// fixed array (faces of up to kMaxFaceRowEdges edges; bigger faces use parity_fill).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>

#include <glm/vec3.hpp>

#include "core/raster/parity_fill.h"
#include "core/shading/lanes.h"

namespace shadelab::core {

/// Faces with more edges go through core::parity_fill.
inline constexpr std::size_t kMaxFaceRowEdges = 32;

namespace face_rows_detail {

/// The smallest integer n with n + 0.5 >= v, clamped to [lo, hi] (as core/raster/parity_fill.cpp:
/// decided by the exact comparison with n + 0.5).
inline int first_centre_at_or_after(double v, int lo, int hi) {
    if (!(v > static_cast<double>(lo) - 0.5)) return lo;
    if (v > static_cast<double>(hi) + 0.5) return hi;
    // A first guess at ceil(v − 0.5) by truncation (std::ceil is a library sequence without
    // SSE4.1), kept as a double too (n is exact in it); the exact tests then settle n, as in
    // parity_fill.cpp, so the result does not depend on the guess.
    const double t = v - 0.5;
    int n = static_cast<int>(t);  // t is in (lo − 1, hi]
    // Round the truncation up where it fell below t, without a branch: whether a crossing's x
    // has a fraction above or below .5 is a coin toss, and a mispredicted branch per crossing
    // cost more than the rest of this function. n is exact as a double, so c is too.
    n += static_cast<int>(static_cast<double>(n) < t);
    double c = static_cast<double>(n);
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

struct Edge {
    double x0, y0, dx, dy, yk, dyk;
    int first, end;
    std::uint32_t id;
};

}  // namespace face_rows_detail

/// first_centre_at_or_after(p.y, 0, height): the first row at or below a vertex, the only row
/// figure walk_face_rows needs per vertex (a renderer computes it once per scene vertex).
inline int vertex_first_row(const glm::dvec3& p, int height) {
    return face_rows_detail::first_centre_at_or_after(p.y, 0, height);
}

/// walk_face_rows with each vertex's first row given: vertex_row[k] == vertex_first_row(screen[k],
/// height) (precondition), so a vertex shared by many faces, or a face walked in several bands,
/// does not recompute it. kPairs: a row with two active edges (every row of a triangle) computes
/// both crossings in one two-lane division (Lane2); false: one edge at a time (the reference;
/// the same values).
template <bool kPairs = true, class Emit>
void walk_face_rows(std::span<const glm::dvec3> screen, const int* vertex_row, int width,
                    int height, int y0, int y1, Emit&& emit) {
    using namespace face_rows_detail;
    Edge edges[kMaxFaceRowEdges];
    std::size_t count = 0;
    int row_lo = height, row_hi = 0;
    const std::size_t n = screen.size();
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t k1 = k + 1 == n ? 0 : k + 1;
        const glm::dvec3& a = screen[k];
        const glm::dvec3& b = screen[k1];
        if (a.y == b.y || !std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) ||
            !std::isfinite(b.y))
            continue;
        const bool down = a.y < b.y;
        const glm::dvec3& top = down ? a : b;
        const glm::dvec3& bottom = down ? b : a;
        const int first = vertex_row[down ? k : k1];
        const int end = vertex_row[down ? k1 : k];
        if (first >= end) continue;
        edges[count++] = Edge{top.x, top.y, bottom.x - top.x, bottom.y - top.y, a.y, b.y - a.y,
                              first, end, static_cast<std::uint32_t>(k)};
        row_lo = std::min(row_lo, first);
        row_hi = std::max(row_hi, end);
    }
    row_lo = std::max(row_lo, y0);
    row_hi = std::min(row_hi, y1);
    struct Active {
        double x;
        const Edge* edge;
    };
    Active active[kMaxFaceRowEdges];
    for (int row = row_lo; row < row_hi; ++row) {
        const double y = static_cast<double>(row) + 0.5;
        std::size_t m = 0;
        if constexpr (kPairs) {
            // Two active edges: both crossings and both edge parameters in two two-lane
            // divisions, each lane the one-edge expression below (same operations, same order),
            // then the pair ordered as the sort below orders it.
            const Edge* pair[2];
            for (std::size_t i = 0; i < count && m <= 2; ++i) {
                const Edge& e = edges[i];
                if (e.first <= row && row < e.end) {
                    if (m < 2) pair[m] = &e;
                    ++m;
                }
            }
            if (m == 2) {
                const Edge& a = *pair[0];
                const Edge& b = *pair[1];
                const Lane2 yy = y;
                const Lane2 xs = Lane2(Double2{a.x0, b.x0}) +
                                 (yy - Lane2(Double2{a.y0, b.y0})) * Lane2(Double2{a.dx, b.dx}) /
                                     Lane2(Double2{a.dy, b.dy});
                const Lane2 ts = (yy - Lane2(Double2{a.yk, b.yk})) / Lane2(Double2{a.dyk, b.dyk});
                const double x[2] = {get(xs, 0), get(xs, 1)};
                const double t[2] = {get(ts, 0), get(ts, 1)};
                const bool swap = x[0] > x[1] || (x[0] == x[1] && a.id > b.id);
                const int l = swap ? 1 : 0;
                const int x0 = first_centre_at_or_after(x[l], 0, width);
                const int x1 = first_centre_at_or_after(x[1 - l], 0, width);
                if (x0 < x1)
                    emit(row, x0, x1, EdgeCrossing{x[l], pair[l]->id, t[l]},
                         EdgeCrossing{x[1 - l], pair[1 - l]->id, t[1 - l]});
                continue;
            }
            m = 0;
        }
        for (std::size_t i = 0; i < count; ++i) {
            const Edge& e = edges[i];
            if (e.first <= row && row < e.end) active[m++] = Active{e.x0 + (y - e.y0) * e.dx / e.dy, &e};
        }
        for (std::size_t i = 1; i < m; ++i) {
            const Active v = active[i];
            std::size_t k = i;
            while (k > 0 && (active[k - 1].x > v.x ||
                             (active[k - 1].x == v.x && active[k - 1].edge->id > v.edge->id))) {
                active[k] = active[k - 1];
                --k;
            }
            active[k] = v;
        }
        for (std::size_t i = 0; i + 1 < m; i += 2) {
            const int x0 = first_centre_at_or_after(active[i].x, 0, width);
            const int x1 = first_centre_at_or_after(active[i + 1].x, 0, width);
            if (x0 < x1) {
                const Edge& l = *active[i].edge;
                const Edge& r = *active[i + 1].edge;
                emit(row, x0, x1, EdgeCrossing{active[i].x, l.id, (y - l.yk) / l.dyk},
                     EdgeCrossing{active[i + 1].x, r.id, (y - r.yk) / r.dyk});
            }
        }
    }
}

/// Calls emit(y, x0, x1, left, right) for each span of the parity fill of the polygon `screen`
/// (x, y in pixels; z ignored) on a width x height canvas, for rows y in [y0, y1) only.
/// Precondition: screen.size() <= kMaxFaceRowEdges.
template <class Emit>
void walk_face_rows(std::span<const glm::dvec3> screen, int width, int height, int y0, int y1,
                    Emit&& emit) {
    int vertex_row[kMaxFaceRowEdges];
    for (std::size_t k = 0; k < screen.size(); ++k)
        vertex_row[k] = vertex_first_row(screen[k], height);
    walk_face_rows(screen, vertex_row, width, height, y0, y1, std::forward<Emit>(emit));
}

}  // namespace shadelab::core
