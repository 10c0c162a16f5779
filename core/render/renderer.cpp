/// \file
/// The renderer's top level: the lecture's pipeline, one stage after another (renderer.h
/// describes each; each stage has a file of its own).

#include "core/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>

#include "core/common/thread_pool.h"
#include "core/render/avx2_paths.h"
#include "core/render/binning.h"
#include "core/render/face_stage.h"
#include "core/render/pipeline.h"
#include "core/render/rasterize.h"
#include "core/render/render_arena.h"
#include "core/render/vertex_stage.h"
#include "core/render/world.h"

namespace shadelab::core {

namespace pipeline {

std::size_t Scratch::bytes() const {
    std::size_t n = world.position.capacity() * sizeof(glm::dvec3) +
                    world.normal.capacity() * sizeof(glm::dvec3) +
                    world.face_normal.capacity() * sizeof(glm::dvec3) +
                    world.object_face.capacity() * sizeof(std::size_t) +
                    (world.own_indices.capacity() + world.own_offsets.capacity() +
                     vertices.row.capacity() +
                     vertices.material.capacity() + bins.start.capacity() +
                     bins.chunk_band.capacity()) *
                        sizeof(std::uint32_t) +
                    bins.bins.capacity() * sizeof(BinEntry) +
                    (vertices.screen.capacity() + vertices.color.capacity()) * sizeof(glm::dvec3) +
                    vertices.flags.capacity() + vertices.drawn.capacity();
    for (const Chunk& c : chunks)
        n += c.faces.capacity() * sizeof(ScreenFace) + c.screen.capacity() * sizeof(glm::dvec3) +
             c.attr.capacity() * sizeof(double) + c.spans.capacity() * sizeof(RowSpan);
    for (const FaceScratch& f : faces)
        n += (f.polygon.capacity() + f.clip_scratch.capacity()) * sizeof(ClipVertex) +
             f.projected.capacity() * sizeof(glm::dvec3) + f.outline.capacity() * sizeof(glm::dvec2) +
             (f.flat_sum.capacity() + f.flat_newell.capacity() + f.flat_point.capacity() +
              f.flat_normal.capacity() + f.flat_color.capacity()) *
                 sizeof(glm::dvec3) +
             f.flat_count.capacity() * sizeof(double);
    for (const BandScratch& b : bands) n += b.depth.capacity() * sizeof(double);
    return n;
}

bool avx2::cpu_has_avx2() noexcept {
#if defined(__x86_64__) && defined(__GNUC__)
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

}  // namespace pipeline

RenderArena::RenderArena() : scratch_(std::make_unique<pipeline::Scratch>()) {}
RenderArena::~RenderArena() = default;
RenderArena::RenderArena(RenderArena&&) noexcept = default;
RenderArena& RenderArena::operator=(RenderArena&&) noexcept = default;
std::size_t RenderArena::bytes() const { return scratch_->bytes(); }
void RenderArena::release() { *scratch_ = pipeline::Scratch{}; }

namespace {

using namespace pipeline;

/// An arena bigger than this after a render is released, so that one huge scene does not pin
/// its memory (a 200k-face scene needs ~30 MB).
constexpr std::size_t kKeptArenaBytes = std::size_t{64} << 20;

/// The preconditions api checks; a broken one is kInvalidArgument.
std::optional<Error> check_scene(const Scene& scene) {
    if (auto problem = validate(scene.camera))
        return Error{ErrorCode::kInvalidArgument, "camera: " + problem->message};
    if (scene.width < 1 || scene.height < 1)
        return Error{ErrorCode::kInvalidArgument, "canvas must be at least 1x1"};
    for (const SceneObject& o : scene.objects) {
        if (!o.mesh.positions.empty() || o.mesh.face_count() > 0)
            if (o.material >= scene.materials.size())
                return Error{ErrorCode::kInvalidArgument, "material index out of range"};
        // The largest index, without a branch per index (the loop vectorizes).
        std::uint32_t largest = 0;
        for (std::uint32_t idx : o.mesh.indices) largest = std::max(largest, idx);
        if (!o.mesh.indices.empty() && largest >= o.mesh.positions.size())
            return Error{ErrorCode::kInvalidArgument, "vertex index out of range"};
        if (!o.mesh.normals.empty() && o.mesh.normals.size() != o.mesh.positions.size())
            return Error{ErrorCode::kInvalidArgument, "normals must match the vertices"};
    }
    return std::nullopt;
}

/// The lecture's lighting of the scene: lights, viewer, attenuation, in world space.
Lighting scene_lighting(const Scene& scene, const World& world) {
    Lighting lighting;
    lighting.ambient = scene.ambient;
    lighting.lights = scene.lights;
    lighting.perspective = scene.camera.projection == Projection::kPerspective;
    lighting.eye = scene.camera.eye;
    lighting.view_to_eye = glm::normalize(scene.camera.eye - scene.camera.target);
    lighting.attenuation = scene.attenuation;
    lighting.k = scene.attenuation_k;
    if (!lighting.perspective && scene.attenuation) {
        // The object nearest to the viewer: min depth over all vertices, culled or clipped ones
        // included.
        double min_depth = std::numeric_limits<double>::infinity();
        for (const glm::dvec3& p : world.position)
            min_depth = std::min(min_depth, -glm::dot(p - scene.camera.eye, lighting.view_to_eye));
        lighting.min_depth = std::isfinite(min_depth) ? min_depth : 0.0;
    }
    finish_lighting(lighting);
    return lighting;
}

/// The stages in order, on `executor` with the arrays of `scratch`.
Result<RenderResult> run_pipeline(const Scene& scene, const RenderOptions& options,
                                  RunControl& control, Executor& executor, Scratch& scratch) {
    RenderResult result;
    result.image = Image8(scene.width, scene.height, to_rgb8(scene.background, 1.0));
    const auto canceled = [] { return fail(ErrorCode::kCanceled, "canceled"); };

    // 1. World space: vertices and normals.
    World& world = scratch.world;
    const Simd simd = resolve_simd(options.simd);
    build_world(scene, simd, executor, world);
    result.stats.vertices = static_cast<std::int64_t>(world.position.size());
    result.stats.faces = static_cast<std::int64_t>(world.face_count());

    // The frame every stage reads: the lighting, one illumination kernel per material.
    Frame frame;
    frame.scene = &scene;
    frame.options = &options;
    frame.width = scene.width;
    frame.height = scene.height;
    frame.stride = options.shading == Shading::kFlat
                       ? 0
                       : (options.shading == Shading::kGouraud ? 3 : 6);
    frame.lighting = scene_lighting(scene, world);
    frame.kernels.reserve(scene.materials.size());
    for (const Material& m : scene.materials) frame.kernels.emplace_back(frame.lighting, m);
    frame.clip_from_world =
        clip_from_view(scene.camera, scene.width, scene.height) * view_from_world(scene.camera);
    frame.simd = simd;

    // 2. Vertices: clip space, pixels where inside near/far.
    if (!vertex_stage(frame, world, control, executor, scratch.vertices)) return canceled();
    control.set_progress(0.05);

    // 3. Faces: Newell normals, clip, project, cull, flat shading.
    std::vector<Chunk>& chunks = scratch.chunks;
    if (!face_stage(frame, world, scratch.vertices, control, executor, chunks, scratch.faces,
                    world.face_normal, scratch.vertices.drawn.data()))
        return canceled();
    // Gouraud's intensities of the vertices the kept faces share.
    if (options.shading == Shading::kGouraud &&
        !light_drawn_vertices(frame, world, control, executor, scratch.vertices))
        return canceled();
    for (const Chunk& c : chunks) {
        result.stats.faces_drawn += c.stats.faces_drawn;
        result.stats.faces_culled += c.stats.faces_culled;
        result.stats.faces_clipped += c.stats.faces_clipped;
        result.stats.faces_outside += c.stats.faces_outside;
        result.stats.faces_degenerate += c.stats.faces_degenerate;
    }

    // 4. Bin the faces into bands of rows, in scene order.
    const int band_count = (scene.height + kBandRows - 1) / kBandRows;
    result.stats.bands = band_count;
    bin_faces(chunks, world, band_count, executor, scratch.bins);

    // 5. Fill the bands: rows by the parity rule (or the seed fill's spans), spans shaded.
    scratch.bands.resize(executor.workers());
    std::vector<std::int64_t> filled, shaded;
    if (!draw_bands(frame, world, scratch.vertices, chunks, scratch.bins, control, executor,
                    scratch.bands, result.image, filled, shaded))
        return canceled();
    for (int b = 0; b < band_count; ++b) {
        result.stats.pixels_filled += filled[static_cast<std::size_t>(b)];
        result.stats.pixels_shaded += shaded[static_cast<std::size_t>(b)];
    }
    control.set_progress(1.0);
    return result;
}

}  // namespace

Simd resolve_simd(Simd requested) noexcept {
    if (requested == Simd::kSse2 || requested == Simd::kScalar) return requested;
    return avx2::kBuilt && avx2::cpu_has_avx2() ? Simd::kAvx2 : Simd::kSse2;
}

Result<RenderResult> render(const Scene& scene, const RenderOptions& options,
                            RunControl& control) {
    if (std::optional<Error> problem = check_scene(scene)) return std::unexpected(*problem);

    // Where to run: the caller's executor, else a pool of options.threads for this render.
    std::optional<InlineExecutor> inline_executor;
    std::optional<ThreadPool> pool;
    Executor* executor = options.executor;
    if (executor == nullptr) {
        const int threads = options.threads > 0
                                ? options.threads
                                : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
        if (threads == 1)
            executor = &inline_executor.emplace();
        else
            executor = &pool.emplace(static_cast<std::size_t>(threads));
    }
    // What to keep the arrays in: the caller's arena, else one for this render.
    std::optional<RenderArena> own_arena;
    RenderArena& arena = options.arena != nullptr ? *options.arena : own_arena.emplace();

    Result<RenderResult> result = run_pipeline(scene, options, control, *executor, arena.scratch());
    if (arena.bytes() > kKeptArenaBytes) arena.release();
    return result;
}

}  // namespace shadelab::core
