#pragma once
/// \file
/// Polygon meshes as value types: positions, optional per-vertex normals and faces stored as one
/// flat index list with offsets (a face may have any number of vertices). Faces are listed
/// counter-clockwise seen from outside (OpenGL's default front face), so the face normal by
/// Newell's method points outward.

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace shadelab::core {

/// Vertex and face counts of a mesh, or of what a primitive will tessellate to (used by api to
/// check request limits before anything is tessellated).
struct MeshCounts {
    std::int64_t vertices = 0;
    std::int64_t faces = 0;
};

/// A polygon mesh in its model space.
struct Mesh {
    std::vector<glm::dvec3> positions;
    /// Empty, or one normal per position. A zero vector means "not given": the renderer derives
    /// it as the normalized sum of the unit normals of the faces that use the vertex.
    std::vector<glm::dvec3> normals;
    /// The vertex indices of all faces, face after face.
    std::vector<std::uint32_t> indices;
    /// Face f uses indices[face_offsets[f] .. face_offsets[f + 1]); always starts with 0.
    std::vector<std::uint32_t> face_offsets{0};

    [[nodiscard]] std::size_t face_count() const noexcept { return face_offsets.size() - 1; }
    /// The vertex indices of face f.
    [[nodiscard]] std::span<const std::uint32_t> face(std::size_t f) const noexcept {
        return {indices.data() + face_offsets[f], face_offsets[f + 1] - face_offsets[f]};
    }
    /// Appends a face. Precondition: every index < positions.size() (checked by api for input).
    void add_face(std::initializer_list<std::uint32_t> vertex_indices);
    void add_face(std::span<const std::uint32_t> vertex_indices);
    [[nodiscard]] MeshCounts counts() const noexcept {
        return {static_cast<std::int64_t>(positions.size()),
                static_cast<std::int64_t>(face_count())};
    }
};

/// Newell's normal of a polygon (Foley et al. 16.2): sum over edges (i, j) of
/// ((yi - yj)(zi + zj), (zi - zj)(xi + xj), (xi - xj)(yi + yj)). Its length is twice the area of
/// the polygon projected on the plane it spans; zero for a degenerate (collinear) polygon.
/// Counter-clockwise vertices seen from the side the normal points to. Not normalized.
glm::dvec3 newell_normal(std::span<const glm::dvec3> polygon);
/// The same for face f of `mesh`, with positions taken from `positions` (e.g. world space).
glm::dvec3 newell_normal(const Mesh& mesh, std::span<const glm::dvec3> positions, std::size_t f);

/// Splits every face of more than three vertices into a fan of triangles around its first vertex
/// (exact for convex planar faces). Normals are kept.
Mesh triangulate_fan(const Mesh& mesh);

}  // namespace shadelab::core
