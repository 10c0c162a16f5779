#include "core/render/face_stage.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include <glm/vec4.hpp>

#include "core/render/avx2_paths.h"
#include "core/render/clip.h"
#include "core/render/face_rows.h"

namespace shadelab::core::pipeline {

bool face_stage(const Frame& frame, const World& world, const Vertices& vertices,
                RunControl& control, Executor& executor, std::vector<Chunk>& chunks,
                std::vector<FaceScratch>& per_worker, std::vector<glm::dvec3>& face_normal,
                std::uint8_t* drawn_vertex) {
    const Scene& scene = *frame.scene;
    const RenderOptions& options = *frame.options;
    const glm::dvec3* position = world.position.data();
    const glm::dmat4& clip_from_world = frame.clip_from_world;
    const double width_d = scene.width, height_d = scene.height;
    const std::vector<glm::dvec3>& screen = vertices.screen;
    const std::vector<int>& vertex_row = vertices.row;
    const std::vector<std::uint8_t>& vertex_flags = vertices.flags;
    // Gouraud: the vertices of the kept indexed faces (their colours, lit after this stage, are
    // read in the bands); several chunks may mark one vertex, all with the same value.
    const auto mark_drawn = [drawn_vertex](const std::uint32_t* idx, std::uint32_t count) {
        for (std::uint32_t k = 0; k < count; ++k)
            std::atomic_ref<std::uint8_t>(drawn_vertex[idx[k]]).store(1, std::memory_order_relaxed);
    };
    const bool gouraud = options.shading == Shading::kGouraud;
    const bool phong = options.shading == Shading::kPhong;
    const bool flat = options.shading == Shading::kFlat;
    std::atomic<bool> canceled{false};
    // Work items: chunks of kChunkFaces faces of one object (one material).
    struct Item {
        std::size_t object, begin, end;
    };
    std::vector<Item> items;
    for (std::size_t i = 0; i + 1 < world.object_face.size(); ++i)
        for (std::size_t b = world.object_face[i]; b < world.object_face[i + 1]; b += kChunkFaces)
            items.push_back({i, b, std::min(world.object_face[i + 1], b + kChunkFaces)});
    const std::size_t chunk_count = items.size();
    chunks.resize(chunk_count);
    // Phong's bands read the unit normal of every drawn face (written below, each chunk its own
    // slots); slots of faces not drawn are never read.
    if (phong) face_normal.resize(world.face_count());
    const std::size_t stride = frame.stride;
    std::mutex progress_mutex;
    std::size_t chunks_done = 0;
    per_worker.resize(executor.workers());
    // Four triangles at a time (AVX2): their Newell vectors, winding and flags in one pass.
    const bool quads = avx2::kBuilt && frame.simd == Simd::kAvx2;
    const std::uint32_t* offsets = world.face_offsets.data();
    const std::uint32_t* indices = world.indices.data();
    const auto prepare_chunk = [&](std::size_t c, std::size_t worker) {
        if (canceled || control.canceled()) {
            canceled = true;
            return;
        }
        Chunk& chunk = chunks[c];
        chunk.faces.clear();
        chunk.screen.clear();
        chunk.attr.clear();
        chunk.spans.clear();
        chunk.stats = {};
        FaceScratch& fs = per_worker[worker];
        std::vector<ClipVertex>& polygon = fs.polygon;
        std::vector<ClipVertex>& scratch = fs.clip_scratch;
        std::vector<glm::dvec3>& projected = fs.projected;
        Contour& outline = fs.outline;
        fs.flat_sum.clear();
        fs.flat_count.clear();
        fs.flat_newell.clear();
        const std::size_t end = items[c].end;
        const std::uint32_t material = scene.objects[items[c].object].material;
        const IlluminationKernel& kernel = frame.kernels[material];
        chunk.faces.reserve(end - items[c].begin);
        // Flat faces are lit after the loop, four at a time where the CPU allows: at the
        // centroid (the mean of the face's vertices: their sum here, divided there) with the
        // unit face normal.
        const auto light_flat = [&](const glm::dvec3& newell, std::uint32_t k_begin,
                                    std::uint32_t k_end) {
            glm::dvec3 sum(0.0);
            for (std::uint32_t k = k_begin; k < k_end; ++k) sum += position[indices[k]];
            fs.flat_sum.push_back(sum);
            fs.flat_count.push_back(static_cast<double>(k_end - k_begin));
            fs.flat_newell.push_back(newell);
        };
        // The usual face, an indexed triangle inside near/far whose corners are lit per vertex
        // (or not at all), drawn: its record (with its vertices' rows, known per vertex) and
        // its flat or Phong figures.
        const auto keep_triangle = [&](std::size_t f, std::uint32_t k_begin,
                                       const glm::dvec3& newell) {
            ++chunk.stats.faces_drawn;
            if (flat) light_flat(newell, k_begin, k_begin + 3);
            if (phong) face_normal[f] = unit_face_normal(newell);
            const std::uint32_t* idx = indices + k_begin;
            if (gouraud) mark_drawn(idx, 3);
            const int r0 = vertex_row[idx[0]], r1 = vertex_row[idx[1]], r2 = vertex_row[idx[2]];
            ScreenFace& kept_face = chunk.faces.emplace_back();
            kept_face.face = static_cast<std::uint32_t>(f);
            kept_face.chunk = ScreenFace::kIndexed;
            kept_face.first = k_begin;
            kept_face.count = 3;
            kept_face.row_lo = std::min(std::min(std::min(scene.height, r0), r1), r2);
            kept_face.row_hi = std::max(std::max(std::max(0, r0), r1), r2);
            kept_face.material = material;
        };
        const bool parity = options.fill == FaceFill::kParity;
        avx2::FaceQuad quad;
        std::size_t quad_end = 0;  // faces [quad_end − 4, quad_end) are in `quad`
        std::size_t next_poll = items[c].begin;
        for (std::size_t f = items[c].begin; f < end; ++f) {
            // Poll often enough that a deadline stops even a scene of huge seed-filled faces.
            if (options.fill == FaceFill::kSeed || f >= next_poll) {
                next_poll = f + 256;
                if (control.canceled()) {
                    canceled = true;
                    return;
                }
            }
            // Four triangles' figures at once where this face starts four triangles; those of
            // them that take the usual path (degenerate, culled or a kept indexed triangle) are
            // done here, the first that does not continues below.
            if (quads && f >= quad_end && f + 4 <= end && offsets[f + 4] - offsets[f] == 12 &&
                offsets[f + 1] - offsets[f] == 3 && offsets[f + 2] - offsets[f + 1] == 3 &&
                offsets[f + 3] - offsets[f + 2] == 3) {
                avx2::face_quad(position, screen.data(), vertex_flags.data(), indices + offsets[f],
                                quad);
                quad_end = f + 4;
                if (parity) {
                    for (; f < quad_end; ++f) {
                        const int t = static_cast<int>(f + 4 - quad_end);
                        if ((quad.degenerate >> t) & 1) {
                            ++chunk.stats.faces_degenerate;
                            continue;
                        }
                        const std::uint8_t fl = quad.flags[t];
                        if ((fl & kInside) == 0 || ((fl & kOwnNormal) == 0 && stride > 0) ||
                            ((quad.nan_y >> t) & 1) != 0)
                            break;
                        if (options.cull_backfaces && ((quad.back >> t) & 1) != 0) {
                            ++chunk.stats.faces_culled;
                            continue;
                        }
                        keep_triangle(f, offsets[f],
                                      {quad.newell[0][t], quad.newell[1][t], quad.newell[2][t]});
                    }
                    if (f == quad_end) {
                        --f;  // the loop's step moves to quad_end
                        continue;
                    }
                }
            }
            ScreenFace out;
            out.face = static_cast<std::uint32_t>(f);
            const std::uint32_t k_begin = offsets[f], k_end = offsets[f + 1];
            const std::uint32_t n_in = k_end - k_begin;
            const std::uint32_t* idx = indices + k_begin;
            const int lane = f < quad_end ? static_cast<int>(f + 4 - quad_end) : -1;
            // Newell's vector (world.h), here where it is read: a zero one is a degenerate face.
            glm::dvec3 newell;
            std::uint8_t all_flags = kInside | kOwnNormal;
            if (lane >= 0) {
                if ((quad.degenerate >> lane) & 1) {
                    ++chunk.stats.faces_degenerate;
                    continue;
                }
                newell = {quad.newell[0][lane], quad.newell[1][lane], quad.newell[2][lane]};
                all_flags = quad.flags[lane];
            } else {
                newell = n_in == 3
                             ? newell_triangle(position[idx[0]], position[idx[1]], position[idx[2]])
                             : newell_vector(position, idx, n_in);
                if (degenerate_newell(newell)) {
                    ++chunk.stats.faces_degenerate;
                    continue;
                }
                for (std::uint32_t k = k_begin; k < k_end; ++k)
                    all_flags &= vertex_flags[indices[k]];
            }
            const bool all_inside = (all_flags & kInside) != 0;
            const bool own_normals = (all_flags & kOwnNormal) != 0;
            // Local vertices when the face is cut, or when a corner is lit with the face normal.
            const bool local = !all_inside || (!own_normals && stride > 0);
            // The unit face normal where something reads it: local corners here, flat lighting
            // and Phong's bands below (drawn faces only).
            glm::dvec3 nf(0.0);
            if (local && (phong || !own_normals)) nf = unit_face_normal(newell);
            if (!local && n_in == 3 && options.fill == FaceFill::kParity) {
                // The usual face, an indexed triangle: the loops below unrolled (the same
                // operations in the same order), unless a y is NaN (then they decide).
                bool nan_y, back;
                if (lane >= 0) {
                    nan_y = ((quad.nan_y >> lane) & 1) != 0;
                    back = ((quad.back >> lane) & 1) != 0;
                } else {
                    const glm::dvec3& a = screen[idx[0]];
                    const glm::dvec3& b = screen[idx[1]];
                    const glm::dvec3& d = screen[idx[2]];
                    nan_y = a.y != a.y || b.y != b.y || d.y != d.y;
                    double area2 = 0.0;
                    area2 -= a.x * b.y - b.x * a.y;
                    area2 -= b.x * d.y - d.x * b.y;
                    area2 -= d.x * a.y - a.x * d.y;
                    back = area2 < 0.0;
                }
                if (!nan_y) {
                    if (options.cull_backfaces && back) {
                        ++chunk.stats.faces_culled;
                        continue;
                    }
                    keep_triangle(f, k_begin, newell);
                    continue;
                }
            }
            bool clipped = false;
            projected.clear();
            polygon.clear();
            if (local) {
                for (std::uint32_t k = k_begin; k < k_end; ++k) {
                    const std::uint32_t v = world.indices[k];
                    ClipVertex cv;
                    // Recomputed here (few faces are cut) rather than stored for every vertex.
                    cv.clip = clip_from_world * glm::dvec4(world.position[v], 1.0);
                    const bool own = world.normal[v] != glm::dvec3(0.0);
                    if (gouraud) {
                        // The vertex's own colour (its object's material is the face's) or the
                        // face normal's.
                        const glm::dvec3 color = kernel(world.position[v], own ? world.normal[v] : nf);
                        cv.attr = {color.r, color.g, color.b, 0, 0, 0};
                    } else if (phong) {
                        const glm::dvec3& p = world.position[v];
                        const glm::dvec3 n = own ? world.normal[v] : nf;
                        cv.attr = {p.x, p.y, p.z, n.x, n.y, n.z};
                    }
                    polygon.push_back(cv);
                }
                if (!all_inside) {
                    clip_near_far(polygon, stride, scratch);
                    clipped = true;
                    if (polygon.size() < 3) {
                        ++chunk.stats.faces_outside;
                        continue;
                    }
                    for (const ClipVertex& cv : polygon) {
                        const double inv_w = 1.0 / cv.clip.w;
                        projected.push_back({(cv.clip.x * inv_w + 1.0) * 0.5 * width_d,
                                             (1.0 - cv.clip.y * inv_w) * 0.5 * height_d,
                                             cv.clip.z * inv_w});
                    }
                } else {
                    for (std::uint32_t k = k_begin; k < k_end; ++k)
                        projected.push_back(screen[world.indices[k]]);
                }
            } else {
                projected.resize(n_in);
                for (std::uint32_t k = 0; k < n_in; ++k)
                    projected[k] = screen[world.indices[k_begin + k]];
            }
            // Winding: the signed area in NDC (y up) is minus the pixel-space (y down) one.
            const std::size_t n = projected.size();
            double area2 = 0.0;
            double y_min = std::numeric_limits<double>::infinity();
            double y_max = -y_min;
            bool nan_y = false;
            for (std::size_t i = 0; i < n; ++i) {
                const glm::dvec3& a = projected[i];
                const glm::dvec3& b = projected[i + 1 == n ? 0 : i + 1];
                area2 -= a.x * b.y - b.x * a.y;
                y_min = std::min(y_min, a.y);
                y_max = std::max(y_max, a.y);
                nan_y = nan_y || a.y != a.y;
            }
            if (options.cull_backfaces && area2 < 0.0) {
                ++chunk.stats.faces_culled;
                continue;
            }
            if (local) {
                out.chunk = static_cast<std::uint32_t>(c);
                out.first = static_cast<std::uint32_t>(chunk.screen.size());
                chunk.screen.insert(chunk.screen.end(), projected.begin(), projected.end());
                for (const ClipVertex& cv : polygon)
                    chunk.attr.insert(chunk.attr.end(), cv.attr.begin(),
                                      cv.attr.begin() + static_cast<std::ptrdiff_t>(stride));
            } else {
                out.chunk = ScreenFace::kIndexed;
                out.first = k_begin;
                if (gouraud && options.fill == FaceFill::kParity) mark_drawn(idx, n_in);
            }
            if (clipped) ++chunk.stats.faces_clipped;
            ++chunk.stats.faces_drawn;
            out.count = static_cast<std::uint32_t>(n);
            out.material = material;
            if (flat) light_flat(newell, k_begin, k_end);
            if (phong) face_normal[f] = local ? nf : unit_face_normal(newell);
            // Rows j whose centre j + 0.5 lies in [y_min, y_max), by the fill's own rule: every
            // edge's rows are among them (binning only has to be conservative; the fill decides
            // the exact rows), and a face is not binned into a band its rows do not reach.
            if (all_inside && !nan_y) {
                // The rule is monotonic in y, so the rows of the extreme vertices are the least
                // and greatest of the vertices' rows, already known (a NaN y, skipped by
                // min/max above, would not be).
                int lo = scene.height, hi = 0;
                for (std::uint32_t k = k_begin; k < k_end; ++k) {
                    const int r = vertex_row[world.indices[k]];
                    lo = std::min(lo, r);
                    hi = std::max(hi, r);
                }
                out.row_lo = lo;
                out.row_hi = hi;
            } else {
                out.row_lo = first_centre_at_or_after(y_min, 0, scene.height);
                out.row_hi = first_centre_at_or_after(y_max, 0, scene.height);
            }
            if (options.fill == FaceFill::kSeed) {
                // Seed fill covers the outline too, which reaches the rows of the vertices.
                outline.clear();
                for (const glm::dvec3& p : projected) outline.push_back({p.x, p.y});
                out.first_span = static_cast<std::uint32_t>(chunk.spans.size());
                seed_fill_face(outline, scene.width, scene.height, options.connectivity,
                               chunk.spans);
                out.span_count = static_cast<std::uint32_t>(chunk.spans.size()) - out.first_span;
                out.row_lo = out.span_count > 0 ? chunk.spans[out.first_span].y : 0;
                out.row_hi = out.span_count > 0 ? chunk.spans.back().y + 1 : 0;
                out.chunk = static_cast<std::uint32_t>(c);  // spans live in this chunk
                if (!local) {
                    // Keep the vertices with the spans: copy them into the arena too.
                    out.first = static_cast<std::uint32_t>(chunk.screen.size());
                    chunk.screen.insert(chunk.screen.end(), projected.begin(), projected.end());
                    for (std::uint32_t k = k_begin; k < k_end; ++k) {
                        const std::uint32_t v = world.indices[k];
                        if (gouraud) {
                            // The vertex's own colour (a kept face's vertices all have a normal).
                            const glm::dvec3 color = kernel(world.position[v], world.normal[v]);
                            chunk.attr.insert(chunk.attr.end(), {color.r, color.g, color.b});
                        } else if (phong) {
                            const glm::dvec3& p = world.position[v];
                            const glm::dvec3& nv = world.normal[v];
                            chunk.attr.insert(chunk.attr.end(), {p.x, p.y, p.z, nv.x, nv.y, nv.z});
                        }
                    }
                }
            }
            // Field by field: a whole-struct copy of `out` reloads its just-stored 4-byte
            // fields in 16-byte pieces (a store-forwarding stall per face), and it keeps `out`
            // in memory rather than in registers.
            ScreenFace& kept_face = chunk.faces.emplace_back();
            kept_face.face = out.face;
            kept_face.chunk = out.chunk;
            kept_face.first = out.first;
            kept_face.count = out.count;
            kept_face.row_lo = out.row_lo;
            kept_face.row_hi = out.row_hi;
            kept_face.material = out.material;
            kept_face.first_span = out.first_span;
            kept_face.span_count = out.span_count;
        }
        if (flat) {
            // Flat colours: the kernel at each drawn face's centroid, four faces at a time with
            // AVX2 (bit for bit the scalar kernel; a chunk's faces share a material), else one
            // by one.
            const std::size_t drawn_count = chunk.faces.size();
            std::vector<glm::dvec3>& point = fs.flat_point;
            std::vector<glm::dvec3>& normal = fs.flat_normal;
            std::vector<glm::dvec3>& color = fs.flat_color;
            point.resize(drawn_count);
            normal.resize(drawn_count);
            color.resize(drawn_count);
            std::size_t i = 0;
            if (quads)
                for (; i + 4 <= drawn_count; i += 4) {
                    avx2::flat_quad(&fs.flat_sum[i], &fs.flat_count[i], &fs.flat_newell[i],
                                    &point[i], &normal[i]);
                    avx2::light_four(kernel, &point[i], &normal[i], &color[i]);
                }
            for (; i < drawn_count; ++i) {
                point[i] = fs.flat_sum[i] / fs.flat_count[i];
                normal[i] = unit_face_normal(fs.flat_newell[i]);
                color[i] = kernel(point[i], normal[i]);
            }
            for (std::size_t j = 0; j < drawn_count; ++j)
                chunk.faces[j].flat = to_rgb8(color[j], options.gamma);
        }
        std::lock_guard lock(progress_mutex);
        ++chunks_done;
        control.set_progress(0.05 + (kGeometryShare - 0.05) * static_cast<double>(chunks_done) /
                                        static_cast<double>(chunk_count));
    };
    executor.parallel_for(chunk_count, prepare_chunk);
    return !canceled;
}

}  // namespace shadelab::core::pipeline
