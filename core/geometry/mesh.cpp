#include "core/geometry/mesh.h"

namespace shadelab::core {

void Mesh::add_face(std::initializer_list<std::uint32_t> vertex_indices) {
    add_face(std::span<const std::uint32_t>(vertex_indices.begin(), vertex_indices.size()));
}

void Mesh::add_face(std::span<const std::uint32_t> vertex_indices) {
    indices.insert(indices.end(), vertex_indices.begin(), vertex_indices.end());
    face_offsets.push_back(static_cast<std::uint32_t>(indices.size()));
}

glm::dvec3 newell_normal(std::span<const glm::dvec3> polygon) {
    glm::dvec3 n(0.0);
    const std::size_t count = polygon.size();
    for (std::size_t i = 0; i < count; ++i) {
        const glm::dvec3& a = polygon[i];
        const glm::dvec3& b = polygon[(i + 1) % count];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

glm::dvec3 newell_normal(const Mesh& mesh, std::span<const glm::dvec3> positions, std::size_t f) {
    const auto face = mesh.face(f);
    glm::dvec3 n(0.0);
    const std::size_t count = face.size();
    for (std::size_t i = 0; i < count; ++i) {
        const glm::dvec3& a = positions[face[i]];
        const glm::dvec3& b = positions[face[(i + 1) % count]];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

Mesh triangulate_fan(const Mesh& mesh) {
    Mesh out;
    out.positions = mesh.positions;
    out.normals = mesh.normals;
    for (std::size_t f = 0; f < mesh.face_count(); ++f) {
        const auto face = mesh.face(f);
        for (std::size_t k = 1; k + 1 < face.size(); ++k) out.add_face({face[0], face[k], face[k + 1]});
    }
    return out;
}

}  // namespace shadelab::core
