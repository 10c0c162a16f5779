#include "core/render/rasterize.h"

#include <algorithm>
#include <atomic>
#include <mutex>

#include "core/render/avx2_paths.h"
#include "core/render/face_rows.h"
#include "core/render/renderer.h"
#include "core/render/span_shading.h"

namespace shadelab::core::pipeline {

bool draw_bands(const Frame& frame, const World& world, const Vertices& vertices,
                const std::vector<Chunk>& chunks, const Bins& bins, RunControl& control,
                Executor& executor, std::vector<BandScratch>& per_worker, Image8& image,
                std::vector<std::int64_t>& filled, std::vector<std::int64_t>& shaded) {
    const Scene& scene = *frame.scene;
    const RenderOptions& options = *frame.options;
    const int band_count = static_cast<int>(bins.start.size()) - 1;
    const std::size_t stride = frame.stride;
    const std::vector<glm::dvec3>& screen = vertices.screen;
    const std::vector<int>& vertex_row = vertices.row;
    const std::vector<glm::dvec3>& vertex_color = vertices.color;
    const bool gouraud = options.shading == Shading::kGouraud;
    const bool phong = options.shading == Shading::kPhong;
    filled.assign(static_cast<std::size_t>(band_count), 0);
    shaded.assign(static_cast<std::size_t>(band_count), 0);
    std::size_t bands_done = 0;
    std::mutex progress_mutex;
    std::atomic<bool> canceled{false};
    const auto draw_band = [&](std::size_t b, std::size_t worker) {
        if (canceled || control.canceled()) {
            canceled = true;
            return;
        }
        const int y0 = static_cast<int>(b) * kBandRows;
        const int y1 = std::min(scene.height, y0 + kBandRows);
        BandScratch& scratch = per_worker[worker];
        FaceShader shader(frame, image, scratch.depth, scratch.phong, scratch.rows);
        shader.begin_band(y0, y1);
        const bool triangles =
            avx2::kBuilt && frame.simd == Simd::kAvx2 && options.fill == FaceFill::kParity;
        // Vertex v as the face's k-th: screen position, first row, and the attributes the
        // shading interpolates (colour for Gouraud, position and normal for Phong).
        auto gather = [&](std::uint32_t v, std::uint32_t k, glm::dvec3* s, int* r, double* attr) {
            s[k] = screen[v];
            r[k] = vertex_row[v];
            if (gouraud) {
                double* a = attr + 3 * k;
                a[0] = vertex_color[v].r, a[1] = vertex_color[v].g, a[2] = vertex_color[v].b;
            } else if (phong) {
                const glm::dvec3& p = world.position[v];
                const glm::dvec3& nv = world.normal[v];
                double* a = attr + 6 * k;
                a[0] = p.x, a[1] = p.y, a[2] = p.z, a[3] = nv.x, a[4] = nv.y, a[5] = nv.z;
            }
        };
        for (std::uint32_t i = bins.start[b]; i < bins.start[b + 1]; ++i) {
            // A band of a huge scene can hold millions of faces: poll every 256.
            if ((i & 255u) == 0 && control.canceled()) {
                canceled = true;
                return;
            }
            const BinEntry& entry = bins.bins[i];
            const ScreenFace& face = *entry.face;
            // The usual face, an indexed triangle, its vertices read where they are (false only
            // for a vertex not finite: then the general path below, which skips such edges).
            if (triangles && entry.v[0] != BinEntry::kNotTriangle) {
                shader.begin_triangle(face, phong ? world.face_normal[face.face] : glm::dvec3(0.0));
                if (shader.indexed_triangle_avx2(vertices, world, entry.v, scene.width)) continue;
            }
            // Only Phong reads the face normal (its zero-normal fallback).
            shader.begin_face(face, phong ? world.face_normal[face.face] : glm::dvec3(0.0));
            // Gather the face's vertices.
            std::vector<glm::dvec3>& fs = shader.screen();
            std::vector<int>& fr = shader.rows();
            std::vector<double>& fa = shader.attr();
            if (face.chunk == ScreenFace::kIndexed) {
                for (std::uint32_t k = 0; k < face.count; ++k)
                    gather(world.indices[face.first + k], k, fs.data(), fr.data(), fa.data());
            } else {
                const Chunk& chunk = chunks[face.chunk];
                std::copy_n(chunk.screen.begin() + face.first, face.count, fs.begin());
                for (std::uint32_t k = 0; k < face.count; ++k)
                    fr[k] = vertex_first_row(fs[k], scene.height);
                std::copy_n(chunk.attr.begin() + static_cast<std::ptrdiff_t>(face.first * stride),
                            face.count * stride, fa.begin());
            }
            if (options.fill == FaceFill::kParity) {
                if (triangles && face.count == 3 &&
                    shader.triangle_avx2(fs.data(), fr.data(), fa.data(), scene.width))
                    continue;
                const auto emit = [&](int y, int x0, int x1, const EdgeCrossing& l,
                                      const EdgeCrossing& r) { shader.span(y, x0, x1, l, r); };
                if (frame.simd == Simd::kScalar)
                    walk_face_rows<false>(fs, fr.data(), scene.width, scene.height, y0, y1, emit);
                else
                    walk_face_rows(fs, fr.data(), scene.width, scene.height, y0, y1, emit);
            } else {
                // Spans are sorted by row; take the rows of this band.
                const RowSpan* spans = chunks[face.chunk].spans.data() + face.first_span;
                std::size_t s = 0;
                while (s < face.span_count) {
                    const int y = spans[s].y;
                    std::size_t j = s;
                    while (j < face.span_count && spans[j].y == y) ++j;
                    if (y >= y0 && y < y1) shade_seed_row(shader, spans + s, j - s, y, scratch);
                    s = j;
                }
            }
        }
        shader.end_band();
        filled[b] = shader.filled_;
        shaded[b] = shader.shaded_;
        std::lock_guard lock(progress_mutex);
        ++bands_done;
        control.set_progress(kGeometryShare + (1.0 - kGeometryShare) *
                                                  static_cast<double>(bands_done) /
                                                  static_cast<double>(band_count));
    };
    executor.parallel_for(static_cast<std::size_t>(band_count), draw_band);
    return !canceled;
}

}  // namespace shadelab::core::pipeline
