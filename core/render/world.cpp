/// \file
/// World space (see world.h): transforms, the faces' indices, derived vertex normals.

#include "core/render/world.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "core/render/avx2_paths.h"
#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

void build_world(const Scene& scene, Simd simd, Executor& executor, World& w) {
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
    w.object_face.resize(scene.objects.size() + 1);
    for (std::size_t i = 0; i <= scene.objects.size(); ++i) w.object_face[i] = base[i].face;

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

    // The faces: one object that keeps its vertex numbers and order reads the mesh's arrays;
    // otherwise they are renumbered into one range (and reversed where the object mirrors: a
    // mirroring transform, det < 0, would turn its faces clockwise seen from outside).
    if (scene.objects.size() == 1 && !frames[0].mirrored) {
        w.indices = scene.objects[0].mesh.indices;
        w.face_offsets = scene.objects[0].mesh.face_offsets;
    } else {
        w.own_indices.resize(total.index);
        w.own_offsets.resize(total.face + 1);
        w.own_offsets[0] = 0;
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            const Mesh& m = scene.objects[i].mesh;
            const Span& b = base[i];
            const auto vb = static_cast<std::uint32_t>(b.vertex);
            for (std::size_t f = 0; f < m.face_count(); ++f) {
                const std::size_t start = b.index + m.face_offsets[f];
                const std::size_t count = m.face_offsets[f + 1] - m.face_offsets[f];
                for (std::size_t k = 0; k < count; ++k)
                    w.own_indices[start + k] = vb + m.indices[m.face_offsets[f] + k];
                if (frames[i].mirrored)
                    std::reverse(w.own_indices.begin() + static_cast<std::ptrdiff_t>(start),
                                 w.own_indices.begin() + static_cast<std::ptrdiff_t>(start + count));
                w.own_offsets[b.face + f + 1] = static_cast<std::uint32_t>(start + count);
            }
        }
        w.indices = w.own_indices;
        w.face_offsets = w.own_offsets;
    }

    // Work items: (object, chunk of its vertices), in a fixed order; each notes whether it left
    // a vertex without a normal.
    struct Item {
        std::size_t object, begin, end;
        bool zero_normal;
    };
    std::vector<Item> items;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Mesh& m = scene.objects[i].mesh;
        for (std::size_t b = 0; b < m.positions.size(); b += kChunkVertices)
            items.push_back({i, b, std::min(m.positions.size(), b + kChunkVertices), false});
    }
    const bool quads = avx2::kBuilt && simd == Simd::kAvx2;
    const auto transform_vertices = [&](std::size_t t, std::size_t) {
        Item& it = items[t];
        const SceneObject& o = scene.objects[it.object];
        const std::size_t vb = base[it.object].vertex;
        const bool given = !o.mesh.normals.empty();
        bool zero = false;
        std::size_t v = it.begin;
        if (quads)
            v = avx2::transform_quads(o.world_from_model, frames[it.object].normal_from_model,
                                      o.mesh.positions.data(), given ? o.mesh.normals.data() : nullptr,
                                      it.begin, it.end, w.position.data() + vb, w.normal.data() + vb,
                                      zero);
        zero = zero || !given;
        for (; v < it.end; ++v) {
            w.position[vb + v] = glm::dvec3(o.world_from_model * glm::dvec4(o.mesh.positions[v], 1.0));
            if (!given) continue;
            const glm::dvec3 n =
                normalized_or_zero(frames[it.object].normal_from_model * o.mesh.normals[v]);
            w.normal[vb + v] = n;
            zero = zero || n == glm::dvec3(0.0);
        }
        if (!given)
            std::fill(w.normal.begin() + static_cast<std::ptrdiff_t>(vb + it.begin),
                      w.normal.begin() + static_cast<std::ptrdiff_t>(vb + it.end), glm::dvec3(0.0));
        it.zero_normal = zero && it.begin < it.end;
    };
    executor.parallel_for(items.size(), transform_vertices);

    // Derived vertex normals: normalized sum of the unit normals of the adjacent faces, for the
    // objects that left a vertex without one.
    std::vector<bool> needs(scene.objects.size(), false);
    for (const Item& it : items) needs[it.object] = needs[it.object] || it.zero_normal;
    bool any = false;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) any = any || needs[i];
    if (!any) return;
    w.face_normal.resize(total.face);
    std::vector<glm::dvec3> sum;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        if (!needs[i]) continue;
        const Span& b = base[i];
        const std::size_t nv = base[i + 1].vertex - b.vertex;
        sum.assign(nv, glm::dvec3(0.0));
        for (std::size_t f = b.face; f < base[i + 1].face; ++f) {
            const std::uint32_t k0 = w.face_offsets[f], k1 = w.face_offsets[f + 1];
            w.face_normal[f] = unit_face_normal(
                newell_vector(w.position.data(), w.indices.data() + k0, k1 - k0));
        }
        for (std::size_t f = b.face; f < base[i + 1].face; ++f)
            for (std::uint32_t k = w.face_offsets[f]; k < w.face_offsets[f + 1]; ++k)
                sum[w.indices[k] - b.vertex] += w.face_normal[f];
        for (std::size_t v = 0; v < nv; ++v)
            if (w.normal[b.vertex + v] == glm::dvec3(0.0))
                w.normal[b.vertex + v] = normalized_or_zero(sum[v]);
    }
}

}  // namespace shadelab::core::pipeline
