/// \file
/// World space (see world.h): transforms, Newell normals, derived vertex normals.

#include "core/render/world.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

void build_world(const Scene& scene, bool all_unit_normals, Executor& executor, World& w) {
    struct Span {
        std::size_t vertex, index, face;  // first slots of the object
    };
    std::vector<Span> base(scene.objects.size() + 1);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Mesh& m = scene.objects[i].mesh;
        base[i + 1] = {base[i].vertex + m.positions.size(), base[i].index + m.indices.size(),
                       base[i].face + m.face_count()};
    }
    const Span total = base.back();
    w.position.resize(total.vertex);
    w.normal.resize(total.vertex);
    w.indices.resize(total.index);
    w.face_offsets.resize(total.face + 1);
    w.face_material.resize(total.face);
    w.face_newell.resize(total.face);
    w.face_normal.resize(total.face);
    w.face_offsets[0] = 0;

    // Per object: the linear part's cofactor matrix transforms normals (the inverse transpose
    // times det, defined for singular matrices too; the sign of det keeps its direction).
    struct ObjectFrame {
        glm::dmat3 normal_from_model;
        bool mirrored;
    };
    std::vector<ObjectFrame> frames;
    for (const SceneObject& o : scene.objects) {
        const glm::dmat4& m = o.world_from_model;
        const glm::dvec3 a0(m[0]), a1(m[1]), a2(m[2]);
        const double det = glm::dot(a0, glm::cross(a1, a2));
        const double sign = det < 0.0 ? -1.0 : 1.0;
        frames.push_back({glm::dmat3(sign * glm::cross(a1, a2), sign * glm::cross(a2, a0),
                                     sign * glm::cross(a0, a1)),
                          det < 0.0});
    }

    // Work items: (object, chunk of its vertices or faces), in a fixed order.
    struct Item {
        std::size_t object, begin, end;
    };
    std::vector<Item> vertex_items, face_items;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Mesh& m = scene.objects[i].mesh;
        for (std::size_t b = 0; b < m.positions.size(); b += kChunkVertices)
            vertex_items.push_back({i, b, std::min(m.positions.size(), b + kChunkVertices)});
        for (std::size_t b = 0; b < m.face_count(); b += kChunkFaces)
            face_items.push_back({i, b, std::min(m.face_count(), b + kChunkFaces)});
    }
    const auto transform_vertices = [&](std::size_t t, std::size_t) {
        const Item& it = vertex_items[t];
        const SceneObject& o = scene.objects[it.object];
        const std::size_t vb = base[it.object].vertex;
        const bool has_normals = !o.mesh.normals.empty();
        for (std::size_t v = it.begin; v < it.end; ++v) {
            w.position[vb + v] = glm::dvec3(o.world_from_model * glm::dvec4(o.mesh.positions[v], 1.0));
            w.normal[vb + v] = has_normals ? normalized_or_zero(frames[it.object].normal_from_model *
                                                                o.mesh.normals[v])
                                           : glm::dvec3(0.0);
        }
    };
    executor.parallel_for(vertex_items.size(), transform_vertices);
    const auto build_faces = [&](std::size_t t, std::size_t) {
        const Item& it = face_items[t];
        const SceneObject& o = scene.objects[it.object];
        const Span& b = base[it.object];
        const auto vb = static_cast<std::uint32_t>(b.vertex);
        for (std::size_t f = it.begin; f < it.end; ++f) {
            const auto face = o.mesh.face(f);
            const std::size_t start = b.index + o.mesh.face_offsets[f];
            for (std::size_t k = 0; k < face.size(); ++k) w.indices[start + k] = vb + face[k];
            // A mirroring transform (det < 0) would turn the faces clockwise seen from outside:
            // reverse their vertex order so they stay front faces.
            if (frames[it.object].mirrored)
                std::reverse(w.indices.begin() + static_cast<std::ptrdiff_t>(start),
                             w.indices.begin() + static_cast<std::ptrdiff_t>(start + face.size()));
            w.face_offsets[b.face + f + 1] = static_cast<std::uint32_t>(start + face.size());
            w.face_material[b.face + f] = o.material;
            glm::dvec3 n(0.0);
            const std::size_t count = face.size();
            if (count == 3) {
                // The loop below unrolled for the usual face (the same sums in the same order).
                const std::uint32_t* idx = w.indices.data() + start;
                const glm::dvec3& p0 = w.position[idx[0]];
                const glm::dvec3& p1 = w.position[idx[1]];
                const glm::dvec3& p2 = w.position[idx[2]];
                n.x += (p0.y - p1.y) * (p0.z + p1.z);
                n.y += (p0.z - p1.z) * (p0.x + p1.x);
                n.z += (p0.x - p1.x) * (p0.y + p1.y);
                n.x += (p1.y - p2.y) * (p1.z + p2.z);
                n.y += (p1.z - p2.z) * (p1.x + p2.x);
                n.z += (p1.x - p2.x) * (p1.y + p2.y);
                n.x += (p2.y - p0.y) * (p2.z + p0.z);
                n.y += (p2.z - p0.z) * (p2.x + p0.x);
                n.z += (p2.x - p0.x) * (p2.y + p0.y);
            } else {
                for (std::size_t i = 0; i < count; ++i) {
                    const glm::dvec3& p = w.position[w.indices[start + i]];
                    const glm::dvec3& q =
                        w.position[w.indices[start + (i + 1 == count ? 0 : i + 1)]];
                    n.x += (p.y - q.y) * (p.z + q.z);
                    n.y += (p.z - q.z) * (p.x + q.x);
                    n.z += (p.x - q.x) * (p.y + q.y);
                }
            }
            w.face_newell[b.face + f] = n;
            if (all_unit_normals) w.face_normal[b.face + f] = unit_face_normal(n);
        }
    };
    executor.parallel_for(face_items.size(), build_faces);

    // Derived vertex normals: normalized sum of the unit normals of the adjacent faces.
    std::vector<glm::dvec3> sum;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Span& b = base[i];
        const std::size_t nv = base[i + 1].vertex - b.vertex;
        bool needs = false;
        for (std::size_t v = 0; v < nv && !needs; ++v) needs = w.normal[b.vertex + v] == glm::dvec3(0.0);
        if (!needs) continue;
        sum.assign(nv, glm::dvec3(0.0));
        if (!all_unit_normals)
            for (std::size_t f = b.face; f < base[i + 1].face; ++f)
                w.face_normal[f] = unit_face_normal(w.face_newell[f]);
        for (std::size_t f = b.face; f < base[i + 1].face; ++f)
            for (std::uint32_t k = w.face_offsets[f]; k < w.face_offsets[f + 1]; ++k)
                sum[w.indices[k] - b.vertex] += w.face_normal[f];
        for (std::size_t v = 0; v < nv; ++v)
            if (w.normal[b.vertex + v] == glm::dvec3(0.0))
                w.normal[b.vertex + v] = normalized_or_zero(sum[v]);
    }
}

}  // namespace shadelab::core::pipeline
