#pragma once
/// \file
/// Stage 1 of the renderer, world space: every object's vertices by its world_from_model matrix
/// and its normals by the cofactor matrix of the linear part (the inverse transpose times the
/// determinant, defined for singular matrices too); each face's Newell vector (Foley et al.,
/// 16.1: the normal of a planar polygon as the sum over its edges, robust for any polygon); and
/// the normals the mesh does not give, as the normalized sum of the adjacent faces' unit normals
/// (a vertex whose sum is zero keeps no normal: each face then lights that corner with its own).

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "core/common/executor.h"
#include "core/render/scene.h"

namespace shadelab::core::pipeline {

/// The scene's meshes in world space, concatenated in object order.
struct World {
    std::vector<glm::dvec3> position;
    std::vector<glm::dvec3> normal;  ///< unit, or zero: use the face normal at each corner
    /// The faces' vertex numbers (into position) and where each face's start (face f: indices
    /// [face_offsets[f], face_offsets[f + 1])): the mesh's own arrays for a scene of one object
    /// that is not mirrored (nothing to renumber or reverse), else copies in `own_indices` and
    /// `own_offsets`.
    std::span<const std::uint32_t> indices;
    std::span<const std::uint32_t> face_offsets;
    std::vector<std::uint32_t> own_indices;
    std::vector<std::uint32_t> own_offsets;
    /// Faces [object_face[i], object_face[i + 1]) are object i's (its material lights them).
    std::vector<std::size_t> object_face;
    /// Unit face normals (unit_face_normal of the face's Newell vector), where something reads
    /// them: build_world writes those of the objects whose vertex normals it derives; the face
    /// stage writes those of the drawn faces under Phong shading (its bands read them). Other
    /// slots hold whatever an earlier render left and are never read.
    std::vector<glm::dvec3> face_normal;

    [[nodiscard]] std::size_t face_count() const { return face_offsets.size() - 1; }
};

/// The unit normal of a face from its Newell vector: zero for a degenerate face.

/// v / |v|, or zero when |v|² is zero or not finite (one division, not three).
inline glm::dvec3 normalized_or_zero(const glm::dvec3& v) {
    const double len2 = glm::dot(v, v);
    if (!(len2 > 0.0) || !std::isfinite(len2)) return glm::dvec3(0.0);
    return v * (1.0 / std::sqrt(len2));
}

/// The unit normal of a face from its Newell vector: zero for a degenerate face.
inline glm::dvec3 unit_face_normal(const glm::dvec3& newell) { return normalized_or_zero(newell); }

/// unit_face_normal(newell) == 0, without the normalization: normalized_or_zero gives zero
/// exactly when the squared length is not a positive finite number (otherwise its largest
/// component times the inverse length is about 1/sqrt(3) or more, never zero).
inline bool degenerate_newell(const glm::dvec3& newell) {
    const double len2 = glm::dot(newell, newell);
    return !(len2 > 0.0) || !std::isfinite(len2);
}

/// Newell's vector of the polygon of `count` vertices of `position` numbered idx[0 .. count):
/// the sum over its edges (p, q) of ((p.y − q.y)(p.z + q.z), (p.z − q.z)(p.x + q.x),
/// (p.x − q.x)(p.y + q.y)), edge by edge from (idx[0], idx[1]) to (idx[count − 1], idx[0]).
[[gnu::always_inline]] inline glm::dvec3 newell_vector(const glm::dvec3* position,
                                                        const std::uint32_t* idx,
                                                        std::size_t count) {
    glm::dvec3 n(0.0);
    for (std::size_t i = 0; i < count; ++i) {
        const glm::dvec3& p = position[idx[i]];
        const glm::dvec3& q = position[idx[i + 1 == count ? 0 : i + 1]];
        n.x += (p.y - q.y) * (p.z + q.z);
        n.y += (p.z - q.z) * (p.x + q.x);
        n.z += (p.x - q.x) * (p.y + q.y);
    }
    return n;
}

/// newell_vector of a triangle, unrolled (the same sums in the same order).
[[gnu::always_inline]] inline glm::dvec3 newell_triangle(const glm::dvec3& p0, const glm::dvec3& p1,
                                                          const glm::dvec3& p2) {
    glm::dvec3 n(0.0);
    n.x += (p0.y - p1.y) * (p0.z + p1.z);
    n.y += (p0.z - p1.z) * (p0.x + p1.x);
    n.z += (p0.x - p1.x) * (p0.y + p1.y);
    n.x += (p1.y - p2.y) * (p1.z + p2.z);
    n.y += (p1.z - p2.z) * (p1.x + p2.x);
    n.z += (p1.x - p2.x) * (p1.y + p2.y);
    n.x += (p2.y - p0.y) * (p2.z + p0.z);
    n.y += (p2.z - p0.z) * (p2.x + p0.x);
    n.z += (p2.x - p0.x) * (p2.y + p0.y);
    return n;
}

/// Builds `w` from `scene` on the executor: vertices in fixed chunks (each writes only its own
/// slots, so the result is the same for any thread count); the faces' indices (a view of the
/// mesh's where nothing changes them); for the objects some of whose vertex normals are not
/// given, the unit normals of their faces and the derived vertex normals. Each face's Newell
/// vector is the face stage's (computed where it is read, once per face). simd: the render's
/// loops (kAvx2: four vertices at a time, the same values).
void build_world(const Scene& scene, Simd simd, Executor& executor, World& w);

}  // namespace shadelab::core::pipeline
