#pragma once
/// \file
/// The rows of one face within a band: the parity fill's edge walker (core/raster/edge_walker.h)
/// over the band's rows, so every face gets exactly the pixels and crossings of the v1 API's
/// parity rule (the walker is the parity fill's own; a test compares the two span by span). What
/// this adds is the band (rows outside [y0, y1) are never visited) and the face's edges in a
/// fixed array (faces of up to kMaxFaceRowEdges edges; bigger ones in a vector, rarely).

#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "core/raster/edge_walker.h"
#include "core/raster/parity_fill.h"

namespace shadelab::core {

/// Faces with up to this many edges keep their edge table on the stack.
inline constexpr std::size_t kMaxFaceRowEdges = 32;

/// first_centre_at_or_after(p.y, 0, height): the first row at or below a vertex, the only row
/// figure walk_face_rows needs per vertex (a renderer computes it once per scene vertex).
inline int vertex_first_row(const glm::dvec3& p, int height) {
    return first_centre_at_or_after(p.y, 0, height);
}

/// Calls emit(y, x0, x1, left, right) for each span of the parity fill of the polygon `screen`
/// (x, y in pixels; z ignored) on a width x height canvas, for rows y in [y0, y1) only, with
/// each vertex's first row given: vertex_row[k] == vertex_first_row(screen[k], height)
/// (precondition), so a vertex shared by many faces, or a face walked in several bands, does
/// not recompute it. kPairs: a row with two active edges (every row of a triangle) computes both
/// crossings in one two-lane division (EdgeWalk::pairs); false: one edge at a time (the
/// reference; the same values).
template <bool kPairs = true, class Emit>
void walk_face_rows(std::span<const glm::dvec3> screen, const int* vertex_row, int width,
                    int height, int y0, int y1, Emit&& emit) {
    (void)height;  // in vertex_row
    const std::size_t n = screen.size();
    ScanEdge fixed_edges[kMaxFaceRowEdges];
    ActiveEdge fixed_active[kMaxFaceRowEdges];
    std::vector<ScanEdge> big_edges;
    std::vector<ActiveEdge> big_active;
    ScanEdge* edges = fixed_edges;
    ActiveEdge* active = fixed_active;
    if (n > kMaxFaceRowEdges) {
        big_edges.resize(n);
        big_active.resize(n);
        edges = big_edges.data();
        active = big_active.data();
    }
    ScanEdge* end = polygon_edges(
        n, [&screen](std::size_t k) -> const glm::dvec3& { return screen[k]; },
        [vertex_row](std::size_t k) { return vertex_row[k]; }, 0, edges);
    if (n > kMaxFaceRowEdges)
        std::sort(edges, end, [](const ScanEdge& l, const ScanEdge& r) {
            return l.first != r.first ? l.first < r.first : l.id < r.id;
        });
    else
        sort_by_first_row(edges, end);
    walk_edges<EdgeWalk{.params = true, .pairs = kPairs}>(
        std::span<const ScanEdge>(edges, end), y0, y1, width, active,
        [&emit](int y, int x0, int x1, const ActiveEdge& l, const ActiveEdge& r) {
            emit(y, x0, x1, EdgeCrossing{l.x, l.edge->id, l.t},
                 EdgeCrossing{r.x, r.edge->id, r.t});
        });
}

/// walk_face_rows with the vertices' first rows computed here.
template <class Emit>
void walk_face_rows(std::span<const glm::dvec3> screen, int width, int height, int y0, int y1,
                    Emit&& emit) {
    std::vector<int> big_rows;
    int fixed_rows[kMaxFaceRowEdges];
    int* vertex_row = fixed_rows;
    if (screen.size() > kMaxFaceRowEdges) {
        big_rows.resize(screen.size());
        vertex_row = big_rows.data();
    }
    for (std::size_t k = 0; k < screen.size(); ++k)
        vertex_row[k] = vertex_first_row(screen[k], height);
    walk_face_rows(screen, vertex_row, width, height, y0, y1, std::forward<Emit>(emit));
}

}  // namespace shadelab::core
