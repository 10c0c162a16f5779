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
    std::vector<std::uint32_t> indices;
    std::vector<std::uint32_t> face_offsets{0};
    std::vector<std::uint32_t> face_material;
    std::vector<glm::dvec3> face_newell;  ///< Newell's vector of each face (not normalized)
    /// unit_face_normal(face_newell): written for every face when build_world is asked to, else
    /// only for the faces of objects whose vertex normals are derived (the face stage
    /// normalizes the others' where it needs them: a square root and a division per face
    /// saved where nothing reads the unit normal).
    std::vector<glm::dvec3> face_normal;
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

/// Builds `w` from `scene` on the executor: vertices and faces in fixed chunks (each writes only
/// its own slots, so the result is the same for any thread count); derived normals per object.
/// all_unit_normals: write face_normal for every face (Phong reads it for every drawn face).
void build_world(const Scene& scene, bool all_unit_normals, Executor& executor, World& w);

}  // namespace shadelab::core::pipeline
