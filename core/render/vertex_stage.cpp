#include "core/render/vertex_stage.h"

#include <algorithm>
#include <atomic>

#include <glm/vec4.hpp>

#include "core/render/avx2_paths.h"
#include "core/render/face_rows.h"

namespace shadelab::core::pipeline {

bool vertex_stage(const Frame& frame, const World& world, RunControl& control, Executor& executor,
                  Vertices& out) {
    const Scene& scene = *frame.scene;
    const std::size_t vertex_count = world.position.size();
    const glm::dmat4& clip_from_world = frame.clip_from_world;
    const double width_d = scene.width, height_d = scene.height;
    // Slots of vertices outside near/far are never read: resize, not assign.
    out.screen.resize(vertex_count);
    out.row.resize(vertex_count);
    out.flags.resize(vertex_count);
    const bool gouraud = frame.options->shading == Shading::kGouraud;
    // Gouraud: colours are read only for the marked vertices, which are all lit (all have a
    // normal of their own); the marks start clear.
    out.color.resize(gouraud ? vertex_count : 0);
    out.drawn.assign(gouraud ? vertex_count : 0, 0);
    // Gouraud lights a vertex with its object's material.
    if (gouraud) {
        out.material.resize(vertex_count);
        std::uint32_t base = 0;
        for (const SceneObject& o : scene.objects) {
            for (std::size_t v = 0; v < o.mesh.positions.size(); ++v)
                out.material[base + v] = o.material;
            base += static_cast<std::uint32_t>(o.mesh.positions.size());
        }
    }
    glm::dvec3* screen = out.screen.data();
    int* vertex_row = out.row.data();
    std::uint8_t* vertex_flags = out.flags.data();
    std::atomic<bool> canceled{false};
    const auto project = [&](std::size_t c, std::size_t) {
        if (control.canceled()) {
            canceled = true;
            return;
        }
        const std::size_t end = std::min(vertex_count, (c + 1) * kChunkVertices);
        std::size_t first_scalar = c * kChunkVertices;
        if (avx2::kBuilt && frame.simd == Simd::kAvx2)
            first_scalar = avx2::project_quads(clip_from_world, world.position.data(),
                                               world.normal.data(), first_scalar, end, width_d,
                                               height_d, scene.height, screen, vertex_row,
                                               vertex_flags);
        for (std::size_t v = first_scalar; v < end; ++v) {
            const glm::dvec4 cv = clip_from_world * glm::dvec4(world.position[v], 1.0);
            const bool in = cv.z + cv.w >= 0.0 && cv.w - cv.z >= 0.0;
            // The face stage reads this byte instead of the vertex and its normal.
            vertex_flags[v] = static_cast<std::uint8_t>(
                (in ? kInside : 0) | (world.normal[v] != glm::dvec3(0.0) ? kOwnNormal : 0));
            if (in) {
                const double inv_w = 1.0 / cv.w;
                screen[v] = {(cv.x * inv_w + 1.0) * 0.5 * width_d,
                             (1.0 - cv.y * inv_w) * 0.5 * height_d, cv.z * inv_w};
                // Once per vertex, not once per face and band that uses it.
                vertex_row[v] = vertex_first_row(screen[v], scene.height);
            }
        }
    };
    executor.parallel_for((vertex_count + kChunkVertices - 1) / kChunkVertices, project);
    return !canceled;
}

bool light_drawn_vertices(const Frame& frame, const World& world, RunControl& control,
                          Executor& executor, Vertices& out) {
    const std::size_t vertex_count = world.position.size();
    std::atomic<bool> canceled{false};
    const auto light = [&](std::size_t c, std::size_t) {
        if (control.canceled()) {
            canceled = true;
            return;
        }
        const std::size_t end = std::min(vertex_count, (c + 1) * kChunkVertices);
        // Four at a time where four neighbours are marked and share a material (AVX2), else
        // one by one.
        for (std::size_t v = c * kChunkVertices; v < end;) {
            if (avx2::kBuilt && frame.simd == Simd::kAvx2 && v + 4 <= end) {
                const std::uint32_t m = out.material[v];
                bool quad = true;
                for (std::size_t k = 0; k < 4; ++k)
                    quad = quad && out.drawn[v + k] != 0 && out.material[v + k] == m;
                if (quad) {
                    avx2::light_four(frame.kernels[m], &world.position[v], &world.normal[v],
                                     &out.color[v]);
                    v += 4;
                    continue;
                }
            }
            if (out.drawn[v] != 0)
                out.color[v] = frame.kernels[out.material[v]](world.position[v], world.normal[v]);
            ++v;
        }
    };
    executor.parallel_for((vertex_count + kChunkVertices - 1) / kChunkVertices, light);
    return !canceled;
}

}  // namespace shadelab::core::pipeline
