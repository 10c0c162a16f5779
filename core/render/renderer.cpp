#include "core/render/renderer.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "core/raster/parity_fill.h"
#include "core/render/clip.h"
#include "core/render/face_rows.h"
#include "core/render/face_seed_fill.h"

namespace shadelab::core {

namespace {

constexpr std::size_t kChunkFaces = 2048;
/// Bits of the per-vertex flags byte of the vertex stage.
constexpr std::uint8_t kInside = 1;     ///< inside the near and far planes
constexpr std::uint8_t kOwnNormal = 2;  ///< has a normal of its own (not zero)
constexpr std::size_t kChunkVertices = 8192;
/// Share of the progress figure for the geometry stages; the bands take the rest.
constexpr double kGeometryShare = 0.2;

/// The helper threads of one render: started once when the render begins and reused by each of
/// its parallel stages (five of them), instead of starting new threads for every stage. The
/// helpers are detached and hold the shared state by shared_ptr: the render never waits for a
/// helper the scheduler has not started yet (a busy machine); such a helper finds no work left.
class Team {
public:
    explicit Team(int threads) : shared_(std::make_shared<Shared>()) {
        for (int t = 1; t < threads; ++t)
            std::thread([shared = shared_] { work(*shared); }).detach();
    }
    ~Team() {
        {
            std::lock_guard lock(shared_->mutex);
            shared_->stop = true;
        }
        shared_->wake.notify_all();
    }
    Team(const Team&) = delete;
    Team& operator=(const Team&) = delete;

    /// Runs fn(i) for i in [0, count) on the helpers and the caller, dynamically scheduled. The
    /// order in which indices run is not fixed, so fn must write only to storage owned by index
    /// i. Returns when every index is done.
    template <class F>
    void parallel_for(std::size_t count, F&& fn) {
        if (count == 0) return;
        auto job = std::make_shared<Job>();
        job->count = count;
        job->fn = std::ref(fn);
        {
            std::lock_guard lock(shared_->mutex);
            shared_->job = job;
            ++shared_->generation;
        }
        shared_->wake.notify_all();
        run(*job);
        std::unique_lock lock(job->mutex);
        job->all_done.wait(lock, [&] { return job->done.load(std::memory_order_acquire) == count; });
    }

private:
    /// One parallel stage. A helper that wakes late keeps its own reference: it finds every index
    /// taken and never calls fn, whose lambda may be gone by then.
    struct Job {
        std::atomic<std::size_t> next{0};
        std::atomic<std::size_t> done{0};
        std::size_t count = 0;
        std::function<void(std::size_t)> fn;
        std::mutex mutex;
        std::condition_variable all_done;
    };
    struct Shared {
        std::mutex mutex;
        std::condition_variable wake;
        std::shared_ptr<Job> job;
        std::uint64_t generation = 0;
        bool stop = false;
    };

    static void run(Job& job) {
        for (;;) {
            const std::size_t i = job.next.fetch_add(1, std::memory_order_relaxed);
            if (i >= job.count) return;
            job.fn(i);
            if (job.done.fetch_add(1, std::memory_order_acq_rel) + 1 == job.count) {
                std::lock_guard lock(job.mutex);
                job.all_done.notify_all();
            }
        }
    }
    static void work(Shared& shared) {
        std::uint64_t seen = 0;
        for (;;) {
            std::shared_ptr<Job> job;
            {
                std::unique_lock lock(shared.mutex);
                shared.wake.wait(lock, [&] { return shared.stop || shared.generation != seen; });
                if (shared.stop) return;
                seen = shared.generation;
                job = shared.job;
            }
            run(*job);
        }
    }

    std::shared_ptr<Shared> shared_;
};

glm::dvec3 normalized_or_zero(const glm::dvec3& v) {
    const double len2 = glm::dot(v, v);
    if (!(len2 > 0.0) || !std::isfinite(len2)) return glm::dvec3(0.0);
    return v * (1.0 / std::sqrt(len2));  // one division, not three
}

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
glm::dvec3 unit_face_normal(const glm::dvec3& newell) { return normalized_or_zero(newell); }

/// unit_face_normal(newell) == 0, without the normalization: normalized_or_zero gives zero
/// exactly when the squared length is not a positive finite number (otherwise its largest
/// component times the inverse length is about 1/sqrt(3) or more, never zero).
bool degenerate_newell(const glm::dvec3& newell) {
    const double len2 = glm::dot(newell, newell);
    return !(len2 > 0.0) || !std::isfinite(len2);
}

/// Builds the World on the team's threads: vertices and faces in fixed chunks (each writes only
/// its own slots, so the result is the same for any thread count); derived normals per object.
void build_world(const Scene& scene, bool all_unit_normals, Team& team, World& w) {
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
    team.parallel_for(vertex_items.size(), [&](std::size_t t) {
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
    });
    team.parallel_for(face_items.size(), [&](std::size_t t) {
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
    });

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

/// A face after clipping and projection, ready to fill. Its vertices are either the scene's
/// (indexed: `first` is an offset into World::indices, data per vertex) or its own (local: after
/// clipping, or with corners lit by the face normal; `first` indexes the chunk's arena).
struct ScreenFace {
    static constexpr std::uint32_t kIndexed = 0xffffffffu;
    std::uint32_t face = 0;  ///< index into the World's faces
    std::uint32_t chunk = kIndexed;
    std::uint32_t first = 0;
    std::uint32_t count = 0;  ///< 0: not drawn
    std::int32_t row_lo = 0, row_hi = 0;  ///< rows [row_lo, row_hi) it may cover
    std::uint32_t material = 0;
    Rgb8 flat{};
    std::uint32_t first_span = 0, span_count = 0;  ///< seed fill coverage in the chunk's arena
};

/// A face in a band's bin: the face, and for an indexed triangle (the usual face) its three
/// vertices, copied from World::indices when binning so that the band loop reads one record.
struct BinEntry {
    static constexpr std::uint32_t kNotTriangle = 0xffffffffu;
    const ScreenFace* face = nullptr;
    std::uint32_t v[3] = {kNotTriangle, 0, 0};  ///< v[0] == kNotTriangle: not an indexed triangle
};

/// Per chunk of faces: the vertices of local faces (x px, y px, z ndc), their attributes, the
/// seed-fill coverage, and the chunk's counts.
struct Chunk {
    std::vector<ScreenFace> faces;  ///< the chunk's drawn faces, in scene order
    std::vector<glm::dvec3> screen;
    std::vector<double> attr;  ///< `stride` per vertex
    std::vector<RowSpan> spans;
    RenderStats stats;
};

/// The per-render arrays, kept per calling thread from one render to the next: a 200k-face
/// scene needs ~30 MB of them, and fresh pages cost a page fault each on first touch (a fifth of
/// a render's time). Every slot a render reads is written by that render first; the contents
/// left over from the previous render are never read. Released when they grow past
/// kKeptScratchBytes, so a huge scene does not pin its memory.
struct Scratch {
    World world;
    std::vector<glm::dvec3> screen;
    std::vector<int> vertex_row;  ///< vertex_first_row of each screen vertex
    std::vector<std::uint8_t> vertex_flags;  ///< kInside | kOwnNormal of each vertex
    std::vector<glm::dvec3> vertex_color;
    std::vector<std::uint32_t> material_of_vertex;
    std::vector<Chunk> chunks;
    std::vector<BinEntry> bins;  ///< the bands' faces, band by band, each in scene order

    [[nodiscard]] std::size_t bytes() const {
        std::size_t n = world.position.capacity() * sizeof(glm::dvec3) +
                        world.normal.capacity() * sizeof(glm::dvec3) +
                        (world.face_normal.capacity() + world.face_newell.capacity()) *
                            sizeof(glm::dvec3) +
                        (world.indices.capacity() + world.face_offsets.capacity() +
                         vertex_row.capacity() + world.face_material.capacity() +
                         material_of_vertex.capacity()) * sizeof(std::uint32_t) +
                        bins.capacity() * sizeof(BinEntry) +
                        (screen.capacity() + vertex_color.capacity()) * sizeof(glm::dvec3) +
                        vertex_flags.capacity();
        for (const Chunk& c : chunks)
            n += c.faces.capacity() * sizeof(ScreenFace) + c.screen.capacity() * sizeof(glm::dvec3) +
                 c.attr.capacity() * sizeof(double) + c.spans.capacity() * sizeof(RowSpan);
        return n;
    }
};
constexpr std::size_t kKeptScratchBytes = std::size_t{64} << 20;  // a 200k-face scene needs ~30 MB

/// Releases the scratch arrays on scope exit when they are too big to keep.
struct ScratchTrim {
    Scratch& scratch;
    ~ScratchTrim() {
        if (scratch.bytes() > kKeptScratchBytes) scratch = Scratch{};
    }
};

struct Frame {
    const Scene* scene = nullptr;
    const RenderOptions* options = nullptr;
    Lighting lighting;
    std::vector<IlluminationKernel> kernels;  ///< per material: illuminate(), inlined
    std::size_t stride = 0;  ///< attributes per vertex: flat 0, Gouraud 3 (colour), Phong 6
    int width = 0, height = 0;
};

#if defined(SHADELAB_HAVE_AVX2_KERNEL)
/// Whether the four-lane (AVX2) loops may run on this CPU. SHADELAB_DISABLE_AVX2 (any value)
/// forces the SSE2 pairs, so that the tests can hold both paths to the same bytes on one machine.
bool has_avx2_cpu() {
    static const bool has =
        __builtin_cpu_supports("avx2") && std::getenv("SHADELAB_DISABLE_AVX2") == nullptr;
    return has;
}

/// color[k] = kernel(position[k], normal[k]) for k < 4, one lane each (IlluminationKernel::shade4,
/// bit for bit the scalar kernel).
__attribute__((target("avx2"))) void light_four(const IlluminationKernel& kernel,
                                                const glm::dvec3* position,
                                                const glm::dvec3* normal, glm::dvec3* color) {
    __m256d p[3], n[3], c[3];
    for (int j = 0; j < 3; ++j) {
        p[j] = _mm256_set_pd(position[3][j], position[2][j], position[1][j], position[0][j]);
        n[j] = _mm256_set_pd(normal[3][j], normal[2][j], normal[1][j], normal[0][j]);
    }
    kernel.shade4(p, n, c);
    for (int j = 0; j < 3; ++j) {
        alignas(32) double lanes[4];
        _mm256_store_pd(lanes, c[j]);
        for (int k = 0; k < 4; ++k) color[k][j] = lanes[k];
    }
}

/// face_rows_detail::first_centre_at_or_after(x, 0, hi) on four lanes: ceil(x − 0.5) clamped to
/// [0, hi]. Exactly the smallest n with n + 0.5 >= x: for x >= 0.25, x − 0.5 is exact (for
/// x < 2^52; beyond, both clamp to hi), and for x in (−0.5, 0.25) both give 0; NaN gives 0 as
/// there (max returns its second operand).
__attribute__((target("avx2"), always_inline)) inline std::array<int, 4> first_centres4(__m256d x,
                                                                                      int hi) {
    const __m256d n =
        _mm256_round_pd(x - _mm256_set1_pd(0.5), _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    const __m256d clamped = _mm256_min_pd(_mm256_max_pd(n, _mm256_setzero_pd()),
                                          _mm256_set1_pd(static_cast<double>(hi)));
    alignas(16) std::array<int, 4> out;
    _mm_store_si128(reinterpret_cast<__m128i*>(out.data()), _mm256_cvttpd_epi32(clamped));
    return out;
}

/// The vertex stage's loop for vertices [begin, end) four at a time (AVX2), each lane the scalar
/// loop's operations: GLM's matrix product (m0·x + m1·y) + (m2·z + m3·1), the near/far test,
/// the divide by w, the viewport and vertex_first_row; screen and row are written for every
/// vertex (those outside near/far are never read). Returns the first vertex left to the
/// scalar loop.
__attribute__((target("avx2"))) std::size_t project_quads(
    const glm::dmat4& m, const glm::dvec3* position, const glm::dvec3* normal, std::size_t begin,
    std::size_t end, double width_d, double height_d, int height, glm::dvec3* screen,
    int* vertex_row, std::uint8_t* flags) {
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    std::size_t v = begin;
    for (; v + 4 <= end; v += 4) {
        const glm::dvec3* p = position + v;
        const __m256d x = _mm256_set_pd(p[3].x, p[2].x, p[1].x, p[0].x);
        const __m256d y = _mm256_set_pd(p[3].y, p[2].y, p[1].y, p[0].y);
        const __m256d z = _mm256_set_pd(p[3].z, p[2].z, p[1].z, p[0].z);
        __m256d clip[4];
        for (int i = 0; i < 4; ++i)
            clip[i] = (_mm256_set1_pd(m[0][i]) * x + _mm256_set1_pd(m[1][i]) * y) +
                      (_mm256_set1_pd(m[2][i]) * z + _mm256_set1_pd(m[3][i]) * one);
        const __m256d in = _mm256_and_pd(_mm256_cmp_pd(clip[2] + clip[3], zero, _CMP_GE_OQ),
                                         _mm256_cmp_pd(clip[3] - clip[2], zero, _CMP_GE_OQ));
        const int in_bits = _mm256_movemask_pd(in);
        const __m256d inv_w = one / clip[3];
        alignas(32) double sx[4], sy[4], sz[4];
        _mm256_store_pd(sx, (clip[0] * inv_w + 1.0) * 0.5 * width_d);
        const __m256d screen_y = (1.0 - clip[1] * inv_w) * 0.5 * height_d;
        _mm256_store_pd(sy, screen_y);
        _mm256_store_pd(sz, clip[2] * inv_w);
        const std::array<int, 4> rows = first_centres4(screen_y, height);
        for (int k = 0; k < 4; ++k) {
            screen[v + k] = {sx[k], sy[k], sz[k]};
            vertex_row[v + k] = rows[static_cast<std::size_t>(k)];
            flags[v + k] = static_cast<std::uint8_t>(((in_bits >> k) & 1) != 0 ? kInside : 0) |
                           static_cast<std::uint8_t>(normal[v + k] != glm::dvec3(0.0) ? kOwnNormal : 0);
        }
    }
    return v;
}
#endif

/// core::quantize, inlined for the per-pixel loops: for gamma 1 and v in (0, 1),
/// floor(255·v + 0.5) is the truncation of the positive 255·v + 0.5 (a test checks the two agree).
inline std::uint8_t q(double v, double gamma) {
    if (gamma != 1.0) return quantize(v, gamma);
    if (!(v > 0.0)) return 0;
    if (v >= 1.0) return 255;
    return static_cast<std::uint8_t>(static_cast<int>(255.0 * v + 0.5));
}

/// q(v, 1.0) on both lanes: 0 where !(v > 0), 255 where v >= 1, else the truncation of
/// 255·v + 0.5 (the same product and sum per lane).
inline std::array<int, 2> quantize_unit2(Double2 v) {
    const Double2 scaled = 255.0 * v + 0.5;
#if defined(__SSE2__)
    const Double2 top = select2(_mm_cmpge_pd(v, splat2(1.0)), splat2(255.0), scaled);
    const __m128i t = _mm_cvttpd_epi32(select2(less2(splat2(0.0), v), top, splat2(0.0)));
    return {_mm_cvtsi128_si32(t), _mm_cvtsi128_si32(_mm_srli_si128(t, 4))};
#else
    std::array<int, 2> out{};
    for (int k = 0; k < 2; ++k)
        out[k] = !(v[k] > 0.0) ? 0 : (v[k] >= 1.0 ? 255 : static_cast<int>(scaled[k]));
    return out;
#endif
}

inline Rgb8 to_rgb8(const glm::dvec3& c, double gamma) {
    return {q(c.r, gamma), q(c.g, gamma), q(c.b, gamma)};
}

/// Fills one face's spans within a band, interpolating depth and attributes. The face's vertices
/// are gathered into `screen_` / `attr_` first (a few per face), so the inner loops see one
/// layout whether the face was indexed or local.
class FaceShader final : public CrossingSink {
public:
    FaceShader(const Frame& frame, Image8& image, std::vector<double>& depth)
        : frame_(frame), image_(image), depth_(depth) {}

    /// Starts the band of rows [y0, y1): clears its depth buffer.
    void begin_band(int y0, int y1) {
        y0_ = y0;
        y1_ = y1;
        depth_.assign(static_cast<std::size_t>(y1 - y0) * static_cast<std::size_t>(frame_.width),
                      std::numeric_limits<double>::infinity());
    }
    void begin_face(const ScreenFace& face, const glm::dvec3& face_normal) {
        face_ = &face;
        kernel_ = &frame_.kernels[face.material];
        face_normal_ = face_normal;
        n_ = face.count;
        screen_.resize(n_);
        rows_.resize(n_);
        attr_.resize(static_cast<std::size_t>(n_) * frame_.stride);
    }
    /// begin_face for a triangle whose vertices the caller keeps (FaceShader::triangle).
    void begin_triangle(const ScreenFace& face, const glm::dvec3& face_normal) {
        face_ = &face;  // flat reads its colour; only Phong reads the kernel
        kernel_ = frame_.options->shading == Shading::kPhong ? &frame_.kernels[face.material] : nullptr;
        face_normal_ = face_normal;
        n_ = 3;
    }
    std::vector<glm::dvec3>& screen() { return screen_; }
    /// vertex_first_row of each gathered vertex.
    std::vector<int>& rows() { return rows_; }
    std::vector<double>& attr() { return attr_; }

    void span(int y, int x0, int x1, const EdgeCrossing& left, const EdgeCrossing& right) override {
        if (y < y0_ || y >= y1_) return;
        double zl, zr;
        std::array<double, kMaxAttributes> al{}, ar{};
        at_crossing(left, zl, al);
        at_crossing(right, zr, ar);
        shade_run(y, x0, x1, left.x, right.x, zl, zr, al, ar);
    }

    /// Shades pixels [x0, x1) of row y with depth and attributes interpolated between the
    /// crossings at xl (zl, al) and xr (zr, ar): s = (i + 0.5 − xl) · 1/(xr − xl), clamped to
    /// [0, 1] for pixels beyond them (seed-filled boundary pixels).
    void shade_run(int y, int x0, int x1, double xl, double xr, double zl, double zr,
                   const std::array<double, kMaxAttributes>& al,
                   const std::array<double, kMaxAttributes>& ar) {
        const double width = xr - xl;
        shade_pixels(y, x0, x1, xl, width > 0.0 ? 1.0 / width : 0.0, zl, zr, al, ar);
    }

    /// shade_run with inv_width = (xr − xl > 0 ? 1 / (xr − xl) : 0) given.
    void shade_pixels(int y, int x0, int x1, double xl, double inv_width, double zl, double zr,
                      const std::array<double, kMaxAttributes>& al,
                      const std::array<double, kMaxAttributes>& ar) {
        filled_ += x1 - x0;
        const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(frame_.width);
        const double gamma = frame_.options->gamma;
        // The depth buffer holds the band's rows only (it stays in cache).
        double* depth = depth_.data() + static_cast<std::size_t>(y - y0_) *
                                            static_cast<std::size_t>(frame_.width);
        std::uint8_t* rgb = image_.rgb.data() + row * 3;
        const double dz = zr - zl;
        const Shading shading = frame_.options->shading;
        if (shading == Shading::kFlat) {
            // One colour: only the depth is interpolated.
            const Rgb8 c = face_->flat;
            for (int i = x0; i < x1; ++i) {
                const double s = std::clamp((i + 0.5 - xl) * inv_width, 0.0, 1.0);
                const double z = zl + s * dz;
                double& d = depth[i];
                if (!(z < d)) continue;
                d = z;
                ++shaded_;
                std::uint8_t* px = rgb + static_cast<std::size_t>(i) * 3;
                px[0] = c[0];
                px[1] = c[1];
                px[2] = c[2];
            }
            return;
        }
        int i = x0;
#if defined(SHADELAB_HAVE_AVX2_KERNEL)
        // Quads for Gouraud only where a span fills one: on shorter spans (tiny faces) the
        // masked lanes cost more than the scalar loop.
        if (shading == Shading::kGouraud && x1 - x0 >= 4 && has_avx2()) {
            const std::array<double, 3> da{ar[0] - al[0], ar[1] - al[1], ar[2] - al[2]};
            gouraud_quads(x0, x1, xl, inv_width, zl, dz, al, da, depth, rgb, gamma);
            return;
        }
        if (shading == Shading::kPhong && has_avx2()) {
            std::array<double, 6> da{};
            for (std::size_t j = 0; j < 6; ++j) da[j] = ar[j] - al[j];
            phong_quads(x0, x1, xl, inv_width, zl, dz, al, da, depth, rgb, gamma);
            return;
        }
#endif
        if (shading == Shading::kPhong) {
            // Pixel pairs, one per lane: the scalar loop's operations in its order on each lane
            // (see Double2), so the bytes are the scalar loop's. The scalar loop below then has
            // nothing left to do.
            const Double2 zero = splat2(0.0), one = splat2(1.0);
            const Double2 infinity = splat2(std::numeric_limits<double>::infinity());
            std::array<double, 6> da{};
            for (std::size_t j = 0; j < 6; ++j) da[j] = ar[j] - al[j];
            // An odd last pixel runs as a pair too, its second lane masked off (a lane costs
            // as much as a pair).
            for (; i < x1; i += 2) {
                const Double2 centre = Double2{static_cast<double>(i), static_cast<double>(i + 1)} + 0.5;
                const Double2 t = (centre - xl) * inv_width;
                // std::clamp(t, 0.0, 1.0)
                const Double2 s = select2(less2(t, zero), zero, select2(less2(one, t), one, t));
                const Double2 z = zl + s * dz;
                const double next_depth =
                    i + 1 < x1 ? depth[i + 1] : -std::numeric_limits<double>::infinity();
                const int nearer = bits2(less2(z, Double2{depth[i], next_depth}));
                if (nearer == 0) continue;
                const Vec3x2 p{al[0] + s * da[0], al[1] + s * da[1], al[2] + s * da[2]};
                Vec3x2 n{al[3] + s * da[3], al[4] + s * da[4], al[5] + s * da[5]};
                // normalized_or_zero(n), then the face normal where that is zero.
                const Double2 len2 = dot2(n, n);
                const Mask2 usable = and2(less2(zero, len2), less2(len2, infinity));
                const Double2 inv = 1.0 / sqrt2(len2);
                for (int j = 0; j < 3; ++j) n[j] = n[j] * inv;
                // The selects only where a lane is not a plain unit normal (rare).
                if (bits2(usable) != 3)
                    for (int j = 0; j < 3; ++j) n[j] = select2(usable, n[j], zero);
                const Mask2 null =
                    and2(and2(equal2(n[0], zero), equal2(n[1], zero)), equal2(n[2], zero));
                if (bits2(null) != 0)
                    for (int j = 0; j < 3; ++j) n[j] = select2(null, splat2(face_normal_[j]), n[j]);
                const Vec3x2 c = (*kernel_)(p, n);
                std::array<std::array<std::uint8_t, 3>, 2> out;
                if (gamma == 1.0) {
                    for (int j = 0; j < 3; ++j) {
                        const std::array<int, 2> v = quantize_unit2(c[j]);
                        out[0][static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(v[0]);
                        out[1][static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(v[1]);
                    }
                } else {
                    for (int k = 0; k < 2; ++k)
                        for (int j = 0; j < 3; ++j)
                            out[static_cast<std::size_t>(k)][static_cast<std::size_t>(j)] =
                                quantize(c[j][k], gamma);
                }
                for (int k = 0; k < 2; ++k) {
                    if ((nearer & (1 << k)) == 0) continue;
                    depth[i + k] = z[k];
                    ++shaded_;
                    std::uint8_t* px = rgb + static_cast<std::size_t>(i + k) * 3;
                    const auto& o = out[static_cast<std::size_t>(k)];
                    px[0] = o[0];
                    px[1] = o[1];
                    px[2] = o[2];
                }
            }
        }
        for (; i < x1; ++i) {
            const double s = std::clamp((i + 0.5 - xl) * inv_width, 0.0, 1.0);
            const double z = zl + s * dz;
            double& d = depth[i];
            if (!(z < d)) continue;
            d = z;
            ++shaded_;
            Rgb8 c{};
            if (shading == Shading::kGouraud) {
                c = {q(al[0] + s * (ar[0] - al[0]), gamma), q(al[1] + s * (ar[1] - al[1]), gamma),
                     q(al[2] + s * (ar[2] - al[2]), gamma)};
            } else {
                const glm::dvec3 p(al[0] + s * (ar[0] - al[0]), al[1] + s * (ar[1] - al[1]),
                                   al[2] + s * (ar[2] - al[2]));
                glm::dvec3 n = normalized_or_zero(glm::dvec3(al[3] + s * (ar[3] - al[3]),
                                                             al[4] + s * (ar[4] - al[4]),
                                                             al[5] + s * (ar[5] - al[5])));
                if (n == glm::dvec3(0.0)) n = face_normal_;
                c = to_rgb8((*kernel_)(p, n), gamma);
            }
            std::uint8_t* px = rgb + static_cast<std::size_t>(i) * 3;
            px[0] = c[0];
            px[1] = c[1];
            px[2] = c[2];
        }
    }

#if defined(SHADELAB_HAVE_AVX2_KERNEL)
    static bool has_avx2() { return has_avx2_cpu(); }

    /// q(v, 1.0) on four lanes: 0 where !(v > 0), 255 where v >= 1, else trunc(255·v + 0.5).
    __attribute__((target("avx2"), always_inline)) static inline __m128i quantize4(__m256d v) {
        const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
        const __m256d top = IlluminationKernel::select4(_mm256_cmp_pd(v, one, _CMP_GE_OQ),
                                                        _mm256_set1_pd(255.0), 255.0 * v + 0.5);
        return _mm256_cvttpd_epi32(
            IlluminationKernel::select4(_mm256_cmp_pd(zero, v, _CMP_LT_OQ), top, zero));
    }

    /// The byte mask of the pixels of a quad set in a four-bit lane mask (RGB, 3 bytes each).
    static constexpr std::array<std::array<std::uint8_t, 16>, 16> kPixelBytes = [] {
        std::array<std::array<std::uint8_t, 16>, 16> m{};
        for (int bits = 0; bits < 16; ++bits)
            for (int k = 0; k < 4; ++k)
                if ((bits & (1 << k)) != 0)
                    for (int c = 0; c < 3; ++c)
                        m[static_cast<std::size_t>(bits)][static_cast<std::size_t>(3 * k + c)] = 0xff;
        return m;
    }();

    /// Gouraud (gamma 1) or flat pixels [x0, x1) of a row, four at a time without a branch per
    /// pixel: per lane the scalar loop's s, z, depth test, colour a + s·da (Gouraud; lanes 1-3
    /// of `a` / `da`, lane 0 being z) and q(v, 1.0) (quantize4), written through masks: depth
    /// by a masked store, the 12 bytes of the quad's pixels by reading them and blending in the
    /// nearer lanes. Precondition: x1 + 3 <= width, so the 12 bytes of every quad lie in the
    /// row (a row belongs to one band, so no other thread writes them).
    __attribute__((target("avx2"))) void masked_quads(int x0, int x1, double xl, double inv_width,
                                                      double zl, double dz, __m256d a, __m256d da,
                                                      double* depth, std::uint8_t* rgb) {
        const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
        const bool flat = frame_.options->shading == Shading::kFlat;
        __m128i bytes = _mm_setzero_si128();  // flat: the face's colour in all four pixels
        if (flat) {
            const Rgb8 c = face_->flat;
            bytes = _mm_setr_epi8(static_cast<char>(c[0]), static_cast<char>(c[1]),
                                  static_cast<char>(c[2]), static_cast<char>(c[0]),
                                  static_cast<char>(c[1]), static_cast<char>(c[2]),
                                  static_cast<char>(c[0]), static_cast<char>(c[1]),
                                  static_cast<char>(c[2]), static_cast<char>(c[0]),
                                  static_cast<char>(c[1]), static_cast<char>(c[2]), 0, 0, 0, 0);
        }
        alignas(32) double av[4], dv[4];
        _mm256_store_pd(av, a);
        _mm256_store_pd(dv, da);
        const __m256d lane = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
        std::int64_t shaded = 0;
        for (int i = x0; i < x1; i += 4) {
            const __m256d centre = (_mm256_set1_pd(static_cast<double>(i)) + lane) + 0.5;
            const __m256d t = (centre - xl) * inv_width;
            // std::clamp(t, 0.0, 1.0)
            const __m256d s = IlluminationKernel::select4(
                _mm256_cmp_pd(t, zero, _CMP_LT_OQ), zero,
                IlluminationKernel::select4(_mm256_cmp_pd(one, t, _CMP_LT_OQ), one, t));
            const __m256d z = zl + s * dz;
            // Lanes at or past x1 are never nearer.
            const __m256d inside = _mm256_cmp_pd(
                lane, _mm256_set1_pd(static_cast<double>(x1 - i)), _CMP_LT_OQ);
            const __m256d nearer =
                _mm256_and_pd(inside, _mm256_cmp_pd(z, _mm256_loadu_pd(depth + i), _CMP_LT_OQ));
            const int bits = _mm256_movemask_pd(nearer);
            if (bits == 0) continue;
            shaded += __builtin_popcount(static_cast<unsigned>(bits));
            _mm256_maskstore_pd(depth + i, _mm256_castpd_si256(nearer), z);
            if (!flat) {
                __m128i q[3];
                for (int j = 0; j < 3; ++j) q[j] = quantize4(av[j + 1] + s * dv[j + 1]);
                // r0..r3 g0..g3 b0..b3 as bytes, then interleaved to r0 g0 b0 r1 g1 b1 ...
                const __m128i packed = _mm_packus_epi16(_mm_packus_epi32(q[0], q[1]),
                                                        _mm_packus_epi32(q[2], q[2]));
                bytes = _mm_shuffle_epi8(packed, _mm_setr_epi8(0, 4, 8, 1, 5, 9, 2, 6, 10, 3, 7,
                                                               11, -1, -1, -1, -1));
            }
            std::uint8_t* px = rgb + static_cast<std::size_t>(i) * 3;
            std::int32_t tail;
            std::memcpy(&tail, px + 8, 4);
            const __m128i old = _mm_insert_epi32(
                _mm_loadl_epi64(reinterpret_cast<const __m128i*>(px)), tail, 2);
            const __m128i mask = _mm_loadu_si128(
                reinterpret_cast<const __m128i*>(kPixelBytes[static_cast<std::size_t>(bits)].data()));
            const __m128i out = _mm_blendv_epi8(old, bytes, mask);
            _mm_storel_epi64(reinterpret_cast<__m128i*>(px), out);
            tail = _mm_extract_epi32(out, 2);
            std::memcpy(px + 8, &tail, 4);
        }
        shaded_ += shaded;
    }

    /// shade_pixels for Gouraud and flat on row y, the crossings' depth and colour interpolated
    /// from the four-lane vertex values (z, r, g, b) at edge parameters tl and tr (at_crossing's
    /// operations on each lane), the pixels as shade_pixels shades them. gamma: the options'.
    __attribute__((target("avx2"), always_inline)) inline void gouraud_or_flat_row(
        int y, int x0, int x1, double xl, double inv_width, __m256d l0, __m256d l1, double tl,
        __m256d r0, __m256d r1, double tr, double gamma) {
        const __m256d left = l0 + _mm256_set1_pd(tl) * (l1 - l0);
        const __m256d right = r0 + _mm256_set1_pd(tr) * (r1 - r0);
        alignas(32) double lv[4], dv[4];
        _mm256_store_pd(lv, left);
        _mm256_store_pd(dv, right - left);  // dz = zr − zl, da[j] = ar[j] − al[j]
        const double zl = lv[0], dz = dv[0];
        filled_ += x1 - x0;
        double* depth = depth_.data() + static_cast<std::size_t>(y - y0_) *
                                            static_cast<std::size_t>(frame_.width);
        std::uint8_t* rgb = image_.rgb.data() +
                            static_cast<std::size_t>(y) * static_cast<std::size_t>(frame_.width) * 3;
        if (frame_.options->shading == Shading::kFlat) {
            const Rgb8 c = face_->flat;
            if (x1 <= frame_.width - 3) {
                masked_quads(x0, x1, xl, inv_width, zl, dz, left, right - left, depth, rgb);
                return;
            }
            shaded_ += scalar_pixels(x0, x1, xl, inv_width, zl, dz, depth, rgb,
                                     [c](double) { return c; });
            return;
        }
        if (gamma == 1.0 && x1 <= frame_.width - 3) {
            masked_quads(x0, x1, xl, inv_width, zl, dz, left, right - left, depth, rgb);
            return;
        }
        if (x1 - x0 >= 4) {
            const std::array<double, kMaxAttributes> al{lv[1], lv[2], lv[3]};
            const std::array<double, 3> da{dv[1], dv[2], dv[3]};
            gouraud_quads(x0, x1, xl, inv_width, zl, dz, al, da, depth, rgb, gamma);
            return;
        }
        const double a0 = lv[1], a1 = lv[2], a2 = lv[3], d0 = dv[1], d1 = dv[2], d2 = dv[3];
        shaded_ += scalar_pixels(x0, x1, xl, inv_width, zl, dz, depth, rgb, [&](double s) {
            return Rgb8{q(a0 + s * d0, gamma), q(a1 + s * d1, gamma), q(a2 + s * d2, gamma)};
        });
    }

    /// The pixels x0..x1 of a row one at a time: span parameter s of each pixel centre, depth
    /// test, then color(s). Returns the pixels shaded. (The short or last-columns spans of
    /// gouraud_or_flat_row.)
    template <class Color>
    __attribute__((always_inline)) static std::int64_t scalar_pixels(
        int x0, int x1, double xl, double inv_width, double zl, double dz, double* depth,
        std::uint8_t* rgb, Color color) {
        std::int64_t shaded = 0;
        for (int i = x0; i < x1; ++i) {
            const double s = std::clamp((i + 0.5 - xl) * inv_width, 0.0, 1.0);
            const double z = zl + s * dz;
            if (!(z < depth[i])) continue;
            depth[i] = z;
            ++shaded;
            const Rgb8 c = color(s);
            std::uint8_t* px = rgb + static_cast<std::size_t>(i) * 3;
            px[0] = c[0];
            px[1] = c[1];
            px[2] = c[2];
        }
        return shaded;
    }

    /// walk_face_rows + span() of a triangle (the band's usual face) in this band, the same
    /// crossings and spans bit for bit in fewer divisions: a row's two active edges need four
    /// quotients, (y − y0)·dx / dy for both crossings and (y − yk)·1 / dyk for both edge
    /// parameters (the product by 1 is exact), done as one four-lane division; and the
    /// 1 / (xr − xl) of four rows as another. s: the vertices (x, y px, z ndc), vrow their
    /// vertex_first_row, attr their attributes (stride each). False, with nothing drawn, when a
    /// vertex's x or y is not finite (walk_face_rows skips such edges).
    __attribute__((target("avx2"))) bool triangle(const glm::dvec3* s, const int* vrow,
                                                  const double* attr, int width) {
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(s[k].x) || !std::isfinite(s[k].y)) return false;
        struct TriEdge {
            double x0, y0, dx, dy, yk, dyk;
        };
        TriEdge e[3];
        int first[3], end[3];
        int lo = y1_, hi = y0_;
        for (int k = 0; k < 3; ++k) {
            const int k1 = k == 2 ? 0 : k + 1;
            const glm::dvec3& a = s[k];
            const glm::dvec3& b = s[k1];
            const bool down = a.y < b.y;
            const glm::dvec3& top = down ? a : b;
            const glm::dvec3& bottom = down ? b : a;
            e[k] = {top.x, top.y, bottom.x - top.x, bottom.y - top.y, a.y, b.y - a.y};
            // A horizontal edge has first == end (one y, one row): never active.
            first[k] = vrow[down ? k : k1];
            end[k] = vrow[down ? k1 : k];
            if (first[k] < end[k]) {
                lo = std::min(lo, first[k]);
                hi = std::max(hi, end[k]);
            }
        }
        lo = std::max(lo, y0_);
        hi = std::min(hi, y1_);
        const std::size_t stride = frame_.stride;
        const double gamma = frame_.options->gamma;
        // Gouraud and flat: depth and colour of vertex k as one four-lane value (z, r, g, b;
        // flat: z, 0, 0, 0), so a crossing's four interpolations are one.
        const Shading shading = frame_.options->shading;
        const bool gouraud_or_flat = shading != Shading::kPhong;
        __m256d zc[3];
        for (int k = 0; k < 3; ++k) {
            const double* a = attr + static_cast<std::size_t>(k) * stride;
            zc[k] = shading == Shading::kGouraud ? _mm256_set_pd(a[2], a[1], a[0], s[k].z)
                                                 : _mm256_set_pd(0.0, 0.0, 0.0, s[k].z);
        }
        for (int r0 = lo; r0 < hi; r0 += 4) {
            const int rows = std::min(4, hi - r0);
            // Row j's crossings and edge parameters, left edge first: (xl, xr, tl, tr).
            alignas(32) double c[4][4] = {};
            int kl[4], kr[4];
            for (int j = 0; j < rows; ++j) {
                const int row = r0 + j;
                // Edge k is active on rows [first, end). On a row of [lo, hi) exactly two are
                // (edge k's rows are those between its end rows, and around a triangle every
                // row lies between the rows of 0 or 2 of its edges): a < b, the first and second.
                const int mask = static_cast<int>(first[0] <= row && row < end[0]) |
                                 (static_cast<int>(first[1] <= row && row < end[1]) << 1) |
                                 (static_cast<int>(first[2] <= row && row < end[2]) << 2);
                const int a = (mask & 1) != 0 ? 0 : 1;
                const int b = (mask & 4) != 0 ? 2 : 1;
                const double y = static_cast<double>(row) + 0.5;
                const __m256d num =
                    (_mm256_set1_pd(y) - _mm256_set_pd(e[b].yk, e[a].yk, e[b].y0, e[a].y0)) *
                    _mm256_set_pd(1.0, 1.0, e[b].dx, e[a].dx);
                const __m256d quotient = num / _mm256_set_pd(e[b].dyk, e[a].dyk, e[b].dy, e[a].dy);
                // (xa, xb, ta, tb): x0 added on the crossing lanes only (t + 0 could turn −0
                // into +0).
                const __m256d v = _mm256_blend_pd(
                    quotient, quotient + _mm256_set_pd(e[b].x0, e[a].x0, e[b].x0, e[a].x0), 0b0011);
                // walk_face_rows' order: by x, ties by edge (a < b); swapped without a branch.
                const __m256d swapped = _mm256_permute_pd(v, 0b0101);
                const __m256d greater = _mm256_cmp_pd(v, swapped, _CMP_GT_OQ);
                _mm256_store_pd(c[j], _mm256_blendv_pd(v, swapped,
                                                       _mm256_permute4x64_pd(greater, 0)));
                const bool swap = (_mm256_movemask_pd(greater) & 1) != 0;
                kl[j] = swap ? b : a;
                kr[j] = a + b - kl[j];
            }
            const __m256d xl = _mm256_set_pd(c[3][0], c[2][0], c[1][0], c[0][0]);
            const __m256d xr = _mm256_set_pd(c[3][1], c[2][1], c[1][1], c[0][1]);
            const std::array<int, 4> ix0 = first_centres4(xl, width), ix1 = first_centres4(xr, width);
            // shade_run's 1 / (xr − xl), four rows at once.
            const __m256d w = xr - xl;
            alignas(32) double inv[4];
            _mm256_store_pd(inv, _mm256_and_pd(_mm256_cmp_pd(w, _mm256_setzero_pd(), _CMP_GT_OQ),
                                               _mm256_set1_pd(1.0) / w));
            double left_x[4], tl[4], tr[4];
            for (int j = 0; j < 4; ++j) {
                left_x[j] = c[j][0];
                tl[j] = c[j][2];
                tr[j] = c[j][3];
            }
            if (gouraud_or_flat) {
                for (int j = 0; j < rows; ++j)
                    if (ix0[j] < ix1[j])
                        gouraud_or_flat_row(r0 + j, ix0[j], ix1[j], left_x[j], inv[j], zc[kl[j]],
                                            zc[kl[j] == 2 ? 0 : kl[j] + 1], tl[j], zc[kr[j]],
                                            zc[kr[j] == 2 ? 0 : kr[j] + 1], tr[j], gamma);
                continue;
            }
            for (int j = 0; j < rows; ++j) {
                if (ix0[j] >= ix1[j]) continue;
                std::array<double, kMaxAttributes> al{}, ar{};
                const auto at = [&](int k0, double t, std::array<double, kMaxAttributes>& out) {
                    const int k1 = k0 == 2 ? 0 : k0 + 1;
                    const double* a0 = attr + static_cast<std::size_t>(k0) * stride;
                    const double* a1 = attr + static_cast<std::size_t>(k1) * stride;
                    for (std::size_t i = 0; i < stride; ++i) out[i] = a0[i] + t * (a1[i] - a0[i]);
                    return s[k0].z + t * (s[k1].z - s[k0].z);
                };
                const double zl = at(kl[j], tl[j], al);
                const double zr = at(kr[j], tr[j], ar);
                shade_pixels(r0 + j, ix0[j], ix1[j], left_x[j], inv[j], zl, zr, al, ar);
            }
        }
        return true;
    }

    /// The part of a quad starting at pixel i that Phong and Gouraud share: the clamped span
    /// parameter s and depth z of each lane (as the scalar loop computes them) and the lanes that
    /// are nearer than the depth buffer (bit k for lane k; lanes past x1 never are).
    struct Quad {
        __m256d s, z;
        int nearer;
    };
    __attribute__((target("avx2"), always_inline)) static inline Quad quad_at(
        int i, int x1, double xl, double inv_width, double zl, double dz, const double* depth) {
        const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
        const double beyond = -std::numeric_limits<double>::infinity();  // never nearer
        const __m256d centre =
            _mm256_set_pd(static_cast<double>(i + 3), static_cast<double>(i + 2),
                          static_cast<double>(i + 1), static_cast<double>(i)) +
            0.5;
        const __m256d t = (centre - xl) * inv_width;
        // std::clamp(t, 0.0, 1.0)
        const __m256d s = IlluminationKernel::select4(
            _mm256_cmp_pd(t, zero, _CMP_LT_OQ), zero,
            IlluminationKernel::select4(_mm256_cmp_pd(one, t, _CMP_LT_OQ), one, t));
        const __m256d z = zl + s * dz;
        const __m256d old = i + 3 < x1 ? _mm256_loadu_pd(depth + i)
                                       : _mm256_set_pd(i + 3 < x1 ? depth[i + 3] : beyond,
                                                       i + 2 < x1 ? depth[i + 2] : beyond,
                                                       i + 1 < x1 ? depth[i + 1] : beyond,
                                                       depth[i]);
        return {s, z, _mm256_movemask_pd(_mm256_cmp_pd(z, old, _CMP_LT_OQ))};
    }

    /// shade_run's Phong pixels four at a time (AVX2), the pair loop's operations on each lane;
    /// lanes past x1 are masked off. da[j] = ar[j] − al[j].
    __attribute__((target("avx2"))) void phong_quads(int x0, int x1, double xl, double inv_width,
                                                     double zl, double dz,
                                                     const std::array<double, kMaxAttributes>& al,
                                                     const std::array<double, 6>& da, double* depth,
                                                     std::uint8_t* rgb, double gamma) {
        const __m256d zero = _mm256_setzero_pd();
        const __m256d infinity = _mm256_set1_pd(std::numeric_limits<double>::infinity());
        for (int i = x0; i < x1; i += 4) {
            const Quad q = quad_at(i, x1, xl, inv_width, zl, dz, depth);
            if (q.nearer == 0) continue;
            const __m256d s = q.s;
            __m256d p[3], n[3], c[3];
            for (std::size_t j = 0; j < 3; ++j) {
                p[j] = al[j] + s * da[j];
                n[j] = al[j + 3] + s * da[j + 3];
            }
            // normalized_or_zero(n), then the face normal where that is zero.
            const __m256d len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
            const __m256d usable = _mm256_and_pd(_mm256_cmp_pd(zero, len2, _CMP_LT_OQ),
                                                 _mm256_cmp_pd(len2, infinity, _CMP_LT_OQ));
            const __m256d inv = 1.0 / _mm256_sqrt_pd(len2);
            for (int j = 0; j < 3; ++j) n[j] = n[j] * inv;
            if (_mm256_movemask_pd(usable) != 15)
                for (int j = 0; j < 3; ++j) n[j] = IlluminationKernel::select4(usable, n[j], zero);
            const __m256d null = _mm256_and_pd(
                _mm256_and_pd(_mm256_cmp_pd(n[0], zero, _CMP_EQ_OQ), _mm256_cmp_pd(n[1], zero, _CMP_EQ_OQ)),
                _mm256_cmp_pd(n[2], zero, _CMP_EQ_OQ));
            if (_mm256_movemask_pd(null) != 0)
                for (int j = 0; j < 3; ++j)
                    n[j] = IlluminationKernel::select4(null, _mm256_set1_pd(face_normal_[j]), n[j]);
            kernel_->shade4(p, n, c);
            store_quad(i, x1 - i, q.nearer, q.z, c, depth, rgb, gamma);
        }
    }

    /// shade_run's Gouraud pixels four at a time (AVX2): the scalar loop's s, z and intensities
    /// on each lane; lanes past x1 are masked off. da[j] = ar[j] − al[j].
    __attribute__((target("avx2"))) void gouraud_quads(int x0, int x1, double xl,
                                                       double inv_width, double zl, double dz,
                                                       const std::array<double, kMaxAttributes>& al,
                                                       const std::array<double, 3>& da,
                                                       double* depth, std::uint8_t* rgb,
                                                       double gamma) {
        for (int i = x0; i < x1; i += 4) {
            const Quad q = quad_at(i, x1, xl, inv_width, zl, dz, depth);
            if (q.nearer == 0) continue;
            const __m256d s = q.s;
            __m256d c[3];
            for (std::size_t j = 0; j < 3; ++j) c[j] = al[j] + s * da[j];
            store_quad(i, x1 - i, q.nearer, q.z, c, depth, rgb, gamma);
        }
    }

    /// Writes the lanes k < count set in `nearer` of a quad starting at pixel i: depth z and the
    /// colour c quantized as q() does.
    __attribute__((target("avx2"))) void store_quad(int i, int count, int nearer, __m256d z,
                                                    const __m256d* c, double* depth,
                                                    std::uint8_t* rgb, double gamma) {
        alignas(16) std::int32_t quantized[3][4];
        if (gamma == 1.0) {
            for (int j = 0; j < 3; ++j)
                _mm_store_si128(reinterpret_cast<__m128i*>(quantized[j]), quantize4(c[j]));
        } else {
            for (int j = 0; j < 3; ++j) {
                alignas(32) double lanes[4];
                _mm256_store_pd(lanes, c[j]);
                for (int k = 0; k < 4; ++k) quantized[j][k] = quantize(lanes[k], gamma);
            }
        }
        alignas(32) double zs[4];
        _mm256_store_pd(zs, z);
        for (int k = 0; k < 4 && k < count; ++k) {
            if ((nearer & (1 << k)) == 0) continue;
            depth[i + k] = zs[k];
            ++shaded_;
            std::uint8_t* px = rgb + static_cast<std::size_t>(i + k) * 3;
            px[0] = static_cast<std::uint8_t>(quantized[0][k]);
            px[1] = static_cast<std::uint8_t>(quantized[1][k]);
            px[2] = static_cast<std::uint8_t>(quantized[2][k]);
        }
    }
#endif

    /// Depth and attributes where an edge of the current face is crossed.
    void at_crossing(const EdgeCrossing& e, double& z, std::array<double, kMaxAttributes>& a) const {
        const std::uint32_t k0 = e.edge;
        const std::uint32_t k1 = e.edge + 1 == n_ ? 0 : e.edge + 1;  // no division per crossing
        z = screen_[k0].z + e.t * (screen_[k1].z - screen_[k0].z);
        const std::size_t stride = frame_.stride;
        const double* a0 = attr_.data() + k0 * stride;
        const double* a1 = attr_.data() + k1 * stride;
        for (std::size_t j = 0; j < stride; ++j) a[j] = a0[j] + e.t * (a1[j] - a0[j]);
    }
    /// Depth and attributes at vertex k of the current face.
    void at_vertex(std::uint32_t k, double& z, std::array<double, kMaxAttributes>& a) const {
        z = screen_[k].z;
        for (std::size_t j = 0; j < frame_.stride; ++j) a[j] = attr_[k * frame_.stride + j];
    }
    [[nodiscard]] const glm::dvec3* screen_data() const { return screen_.data(); }
    [[nodiscard]] std::uint32_t vertex_count() const { return n_; }

    std::int64_t filled_ = 0;
    std::int64_t shaded_ = 0;

private:
    const Frame& frame_;
    Image8& image_;
    std::vector<double>& depth_;
    int y0_ = 0, y1_ = 0;
    const ScreenFace* face_ = nullptr;
    std::vector<glm::dvec3> screen_;
    std::vector<int> rows_;
    std::vector<double> attr_;
    std::uint32_t n_ = 0;
    const IlluminationKernel* kernel_ = nullptr;
    glm::dvec3 face_normal_{0.0};
};

/// Shades the seed-fill coverage of the current face on row y (see renderer.h for the rule).
void shade_seed_row(FaceShader& shader, const RowSpan* spans, std::size_t count, int y,
                    std::vector<EdgeCrossing>& crossings) {
    const glm::dvec3* s = shader.screen_data();
    const std::uint32_t n = shader.vertex_count();
    // The row's crossings, computed as the parity fill computes them.
    crossings.clear();
    const double yc = y + 0.5;
    for (std::uint32_t k = 0; k < n; ++k) {
        const glm::dvec3& a = s[k];
        const glm::dvec3& b = s[k + 1 == n ? 0 : k + 1];
        if (a.y == b.y) continue;
        const bool a_low = a.y < b.y;
        const glm::dvec3& lo = a_low ? a : b;
        const glm::dvec3& hi = a_low ? b : a;
        if (!(lo.y <= yc && yc < hi.y)) continue;
        const double x = lo.x + (yc - lo.y) * (hi.x - lo.x) / (hi.y - lo.y);
        const double t = (yc - a.y) / (b.y - a.y);
        crossings.push_back({x, k, t});
    }
    std::sort(crossings.begin(), crossings.end(),
              [](const EdgeCrossing& p, const EdgeCrossing& r) { return p.x < r.x; });
    std::array<double, kMaxAttributes> al{}, ar{};
    double zl = 0, zr = 0;
    for (std::size_t i = 0; i < count; ++i) {
        const RowSpan& span = spans[i];
        if (crossings.size() < 2) {
            // No crossing on this row: every pixel takes the nearest vertex.
            for (int x = span.x0; x < span.x1; ++x) {
                std::uint32_t best = 0;
                double best_d = std::numeric_limits<double>::infinity();
                for (std::uint32_t k = 0; k < n; ++k) {
                    const double dx = s[k].x - (x + 0.5), dy = s[k].y - yc;
                    const double d = dx * dx + dy * dy;
                    if (d < best_d) {
                        best_d = d;
                        best = k;
                    }
                }
                shader.at_vertex(best, zl, al);
                shader.shade_run(y, x, x + 1, 0.0, 0.0, zl, zl, al, al);
            }
            continue;
        }
        // Each pixel: the crossing pair (xl, xr) holding its centre, else the pair nearest it.
        for (int x = span.x0; x < span.x1; ++x) {
            const double c = x + 0.5;
            std::size_t best = 0;
            double best_d = std::numeric_limits<double>::infinity();
            for (std::size_t p = 0; p + 1 < crossings.size(); p += 2) {
                const double xl = crossings[p].x, xr = crossings[p + 1].x;
                const double d = c < xl ? xl - c : (c >= xr ? c - xr : 0.0);
                if (d < best_d) {
                    best_d = d;
                    best = p;
                }
            }
            shader.at_crossing(crossings[best], zl, al);
            shader.at_crossing(crossings[best + 1], zr, ar);
            shader.shade_run(y, x, x + 1, crossings[best].x, crossings[best + 1].x, zl, zr, al, ar);
        }
    }
}

}  // namespace

Result<RenderResult> render(const Scene& scene, const RenderOptions& options,
                            RunControl& control) {
    if (auto problem = validate(scene.camera))
        return fail(ErrorCode::kInvalidArgument, "camera: " + problem->message);
    if (scene.width < 1 || scene.height < 1)
        return fail(ErrorCode::kInvalidArgument, "canvas must be at least 1x1");
    for (const SceneObject& o : scene.objects) {
        if (!o.mesh.positions.empty() || o.mesh.face_count() > 0)
            if (o.material >= scene.materials.size())
                return fail(ErrorCode::kInvalidArgument, "material index out of range");
        for (std::uint32_t idx : o.mesh.indices)
            if (idx >= o.mesh.positions.size())
                return fail(ErrorCode::kInvalidArgument, "vertex index out of range");
        if (!o.mesh.normals.empty() && o.mesh.normals.size() != o.mesh.positions.size())
            return fail(ErrorCode::kInvalidArgument, "normals must match the vertices");
    }
    const int threads = options.threads > 0
                            ? options.threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

    RenderResult result;
    result.image = Image8(scene.width, scene.height,
                          to_rgb8(scene.background, 1.0));

    // ---- World space ---------------------------------------------------------------------
    thread_local Scratch kept;
    const ScratchTrim trim{kept};
    World& world = kept.world;
    Team team(threads);
    // Phong reads every drawn face's unit normal in the bands; the other shadings normalize
    // in the face stage, and only the faces that need it.
    build_world(scene, options.shading == Shading::kPhong, team, world);
    const std::size_t vertex_count = world.position.size();
    const std::size_t face_count = world.face_newell.size();
    result.stats.vertices = static_cast<std::int64_t>(vertex_count);
    result.stats.faces = static_cast<std::int64_t>(face_count);

    Frame frame;
    frame.scene = &scene;
    frame.options = &options;
    frame.width = scene.width;
    frame.height = scene.height;
    frame.stride = options.shading == Shading::kFlat ? 0 : (options.shading == Shading::kGouraud ? 3 : 6);
    Lighting& lighting = frame.lighting;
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
    frame.kernels.reserve(scene.materials.size());
    for (const Material& m : scene.materials) frame.kernels.emplace_back(lighting, m);

    // ---- Vertices: clip space, pixels where inside near/far, Gouraud's intensities -------
    const glm::dmat4 clip_from_world =
        clip_from_view(scene.camera, scene.width, scene.height) * view_from_world(scene.camera);
    const double width_d = scene.width, height_d = scene.height;
    // Slots of vertices outside near/far are never read: resize, not assign.
    std::vector<glm::dvec3>& screen = kept.screen;
    screen.resize(vertex_count);
    std::vector<int>& vertex_row = kept.vertex_row;
    vertex_row.resize(vertex_count);
    std::vector<std::uint8_t>& vertex_flags = kept.vertex_flags;
    vertex_flags.resize(vertex_count);
    const bool gouraud = options.shading == Shading::kGouraud;
    const bool phong = options.shading == Shading::kPhong;
    const bool flat = options.shading == Shading::kFlat;
    // Read only for vertices with their own normal, which are all written.
    std::vector<glm::dvec3>& vertex_color = kept.vertex_color;
    vertex_color.resize(gouraud ? vertex_count : 0);
    // Gouraud lights a vertex with its object's material.
    std::vector<std::uint32_t>& material_of_vertex = kept.material_of_vertex;
    if (gouraud) {
        material_of_vertex.resize(vertex_count);
        std::uint32_t base = 0;
        for (const SceneObject& o : scene.objects) {
            for (std::size_t v = 0; v < o.mesh.positions.size(); ++v)
                material_of_vertex[base + v] = o.material;
            base += static_cast<std::uint32_t>(o.mesh.positions.size());
        }
    }
    std::atomic<bool> canceled{false};
    const std::size_t vertex_chunks = (vertex_count + kChunkVertices - 1) / kChunkVertices;
    team.parallel_for(vertex_chunks, [&](std::size_t c) {
        if (control.canceled()) {
            canceled = true;
            return;
        }
        const std::size_t end = std::min(vertex_count, (c + 1) * kChunkVertices);
        std::size_t first_scalar = c * kChunkVertices;
#if defined(SHADELAB_HAVE_AVX2_KERNEL)
        if (has_avx2_cpu())
            first_scalar = project_quads(clip_from_world, world.position.data(), world.normal.data(),
                                         first_scalar, end, width_d, height_d, scene.height,
                                         screen.data(), vertex_row.data(), vertex_flags.data());
#endif
        for (std::size_t v = first_scalar; v < end; ++v) {
            const glm::dvec4 cv = clip_from_world * glm::dvec4(world.position[v], 1.0);
            const bool in = cv.z + cv.w >= 0.0 && cv.w - cv.z >= 0.0;
            // The face stage reads this byte instead of the vertex and its normal.
            vertex_flags[v] = static_cast<std::uint8_t>((in ? kInside : 0) |
                                                  (world.normal[v] != glm::dvec3(0.0) ? kOwnNormal : 0));
            if (in) {
                const double inv_w = 1.0 / cv.w;
                screen[v] = {(cv.x * inv_w + 1.0) * 0.5 * width_d,
                             (1.0 - cv.y * inv_w) * 0.5 * height_d, cv.z * inv_w};
                // Once per vertex, not once per face and band that uses it.
                vertex_row[v] = vertex_first_row(screen[v], scene.height);
            }
        }
        // Gouraud's vertex intensities (vertices without a normal of their own are lit per
        // face): four at a time where four neighbours share a material (AVX2), else one by one.
        if (!gouraud) return;
        const glm::dvec3 zero(0.0);
        for (std::size_t v = c * kChunkVertices; v < end;) {
#if defined(SHADELAB_HAVE_AVX2_KERNEL)
            if (v + 4 <= end && has_avx2_cpu()) {
                const std::uint32_t m = material_of_vertex[v];
                bool quad = true;
                for (std::size_t k = 0; k < 4; ++k)
                    quad = quad && material_of_vertex[v + k] == m && world.normal[v + k] != zero;
                if (quad) {
                    light_four(frame.kernels[m], &world.position[v], &world.normal[v],
                               &vertex_color[v]);
                    v += 4;
                    continue;
                }
            }
#endif
            if (world.normal[v] != zero)
                vertex_color[v] =
                    frame.kernels[material_of_vertex[v]](world.position[v], world.normal[v]);
            ++v;
        }
    });
    if (canceled) return fail(ErrorCode::kCanceled, "canceled");
    control.set_progress(0.05);

    // ---- Faces: clip, project, cull, flat shading ---------------------------------------
    const std::size_t chunk_count = (face_count + kChunkFaces - 1) / kChunkFaces;
    std::vector<Chunk>& chunks = kept.chunks;
    chunks.resize(chunk_count);
    const std::size_t stride = frame.stride;
    std::mutex progress_mutex;
    std::size_t chunks_done = 0;
    team.parallel_for(chunk_count, [&](std::size_t c) {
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
        std::vector<ClipVertex> polygon, scratch;
        std::vector<glm::dvec3> projected;
        std::vector<glm::dvec3> flat_point, flat_normal, flat_color;  // per drawn face, flat only
        Contour outline;
        const std::size_t end = std::min(face_count, (c + 1) * kChunkFaces);
        chunk.faces.reserve(end - c * kChunkFaces);
        // Flat faces are lit after the loop, four at a time where the CPU allows: at the
        // centroid (the mean of the face's vertices) with the unit face normal.
        const auto light_flat = [&](std::size_t f, std::uint32_t k_begin, std::uint32_t k_end) {
            glm::dvec3 centroid(0.0);
            for (std::uint32_t k = k_begin; k < k_end; ++k) centroid += world.position[world.indices[k]];
            centroid /= static_cast<double>(k_end - k_begin);
            flat_point.push_back(centroid);
            flat_normal.push_back(unit_face_normal(world.face_newell[f]));
        };
        for (std::size_t f = c * kChunkFaces; f < end; ++f) {
            // Poll often enough that a deadline stops even a scene of huge seed-filled faces.
            if ((options.fill == FaceFill::kSeed || (f & 255u) == 0) && control.canceled()) {
                canceled = true;
                return;
            }
            ScreenFace out;
            out.face = static_cast<std::uint32_t>(f);
            if (degenerate_newell(world.face_newell[f])) {
                ++chunk.stats.faces_degenerate;
                continue;
            }
            const IlluminationKernel& kernel = frame.kernels[world.face_material[f]];
            const std::uint32_t k_begin = world.face_offsets[f], k_end = world.face_offsets[f + 1];
            const std::uint32_t n_in = k_end - k_begin;
            std::uint8_t all_flags = kInside | kOwnNormal;
            for (std::uint32_t k = k_begin; k < k_end; ++k)
                all_flags &= vertex_flags[world.indices[k]];
            const bool all_inside = (all_flags & kInside) != 0;
            const bool own_normals = (all_flags & kOwnNormal) != 0;
            // Local vertices when the face is cut, or when a corner is lit with the face normal.
            const bool local = !all_inside || (!own_normals && stride > 0);
            // The unit face normal where something reads it: local corners here, flat lighting
            // below (drawn faces only), Phong's bands (normalized for every face beforehand).
            glm::dvec3 nf(0.0);
            if (phong || (local && !own_normals)) nf = phong ? world.face_normal[f]
                                                              : unit_face_normal(world.face_newell[f]);
            if (!local && n_in == 3 && options.fill == FaceFill::kParity) {
                // The usual face, an indexed triangle: the loops below unrolled (the same
                // operations in the same order), unless a y is NaN (then they decide).
                const std::uint32_t* idx = world.indices.data() + k_begin;
                const glm::dvec3& a = screen[idx[0]];
                const glm::dvec3& b = screen[idx[1]];
                const glm::dvec3& d = screen[idx[2]];
                if (!(a.y != a.y || b.y != b.y || d.y != d.y)) {
                    double area2 = 0.0;
                    area2 -= a.x * b.y - b.x * a.y;
                    area2 -= b.x * d.y - d.x * b.y;
                    area2 -= d.x * a.y - a.x * d.y;
                    if (options.cull_backfaces && area2 < 0.0) {
                        ++chunk.stats.faces_culled;
                        continue;
                    }
                    ++chunk.stats.faces_drawn;
                    if (flat) light_flat(f, k_begin, k_end);
                    const int r0 = vertex_row[idx[0]], r1 = vertex_row[idx[1]], r2 = vertex_row[idx[2]];
                    ScreenFace& kept_face = chunk.faces.emplace_back();
                    kept_face.face = static_cast<std::uint32_t>(f);
                    kept_face.chunk = ScreenFace::kIndexed;
                    kept_face.first = k_begin;
                    kept_face.count = 3;
                    kept_face.row_lo = std::min(std::min(std::min(scene.height, r0), r1), r2);
                    kept_face.row_hi = std::max(std::max(std::max(0, r0), r1), r2);
                    kept_face.material = world.face_material[f];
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
                        const glm::dvec3 color =
                            own ? vertex_color[v]
                                : kernel(world.position[v], nf);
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
            }
            if (clipped) ++chunk.stats.faces_clipped;
            ++chunk.stats.faces_drawn;
            out.count = static_cast<std::uint32_t>(n);
            out.material = world.face_material[f];
            if (flat) light_flat(f, k_begin, k_end);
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
                out.row_lo = face_rows_detail::first_centre_at_or_after(y_min, 0, scene.height);
                out.row_hi = face_rows_detail::first_centre_at_or_after(y_max, 0, scene.height);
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
                            chunk.attr.insert(chunk.attr.end(),
                                              {vertex_color[v].r, vertex_color[v].g, vertex_color[v].b});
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
            // Flat colours: the kernel at each drawn face's centroid, four faces of one material
            // at a time with AVX2 (bit for bit the scalar kernel), else one by one.
            const std::size_t drawn_count = chunk.faces.size();
            flat_color.resize(drawn_count);
            for (std::size_t i = 0; i < drawn_count;) {
#if defined(SHADELAB_HAVE_AVX2_KERNEL)
                if (i + 4 <= drawn_count && has_avx2_cpu()) {
                    const std::uint32_t m = chunk.faces[i].material;
                    if (chunk.faces[i + 1].material == m && chunk.faces[i + 2].material == m &&
                        chunk.faces[i + 3].material == m) {
                        light_four(frame.kernels[m], &flat_point[i], &flat_normal[i], &flat_color[i]);
                        i += 4;
                        continue;
                    }
                }
#endif
                flat_color[i] = frame.kernels[chunk.faces[i].material](flat_point[i], flat_normal[i]);
                ++i;
            }
            for (std::size_t i = 0; i < drawn_count; ++i)
                chunk.faces[i].flat = to_rgb8(flat_color[i], options.gamma);
        }
        std::lock_guard lock(progress_mutex);
        ++chunks_done;
        control.set_progress(0.05 + (kGeometryShare - 0.05) * static_cast<double>(chunks_done) /
                                        static_cast<double>(chunk_count));
    });
    if (canceled) return fail(ErrorCode::kCanceled, "canceled");
    for (const Chunk& c : chunks) {
        result.stats.faces_drawn += c.stats.faces_drawn;
        result.stats.faces_culled += c.stats.faces_culled;
        result.stats.faces_clipped += c.stats.faces_clipped;
        result.stats.faces_outside += c.stats.faces_outside;
        result.stats.faces_degenerate += c.stats.faces_degenerate;
    }

    // ---- Bin faces into bands of rows, in scene order -------------------------------------
    const int band_count = (scene.height + kBandRows - 1) / kBandRows;
    result.stats.bands = band_count;
    // Drawn faces in scene order: chunk by chunk.
    std::vector<std::uint32_t> bin_size(static_cast<std::size_t>(band_count) + 1, 0);
    for (const Chunk& c : chunks)
        for (const ScreenFace& face : c.faces) {
            if (face.row_lo >= face.row_hi) continue;
            for (int b = face.row_lo / kBandRows; b <= (face.row_hi - 1) / kBandRows; ++b)
                ++bin_size[static_cast<std::size_t>(b) + 1];
        }
    for (std::size_t b = 1; b < bin_size.size(); ++b) bin_size[b] += bin_size[b - 1];
    std::vector<BinEntry>& bins = kept.bins;
    bins.resize(bin_size.back());
    {
        std::vector<std::uint32_t> fill_at(bin_size.begin(), bin_size.end() - 1);
        for (const Chunk& c : chunks)
            for (const ScreenFace& face : c.faces) {
                if (face.row_lo >= face.row_hi) continue;
                BinEntry entry;
                entry.face = &face;
                if (face.count == 3 && face.chunk == ScreenFace::kIndexed)
                    for (int k = 0; k < 3; ++k) entry.v[k] = world.indices[face.first + k];
                for (int b = face.row_lo / kBandRows; b <= (face.row_hi - 1) / kBandRows; ++b)
                    bins[fill_at[static_cast<std::size_t>(b)]++] = entry;
            }
    }

    // ---- Fill the bands ------------------------------------------------------------------
    std::vector<std::int64_t> band_filled(static_cast<std::size_t>(band_count), 0);
    std::vector<std::int64_t> band_shaded(static_cast<std::size_t>(band_count), 0);
    std::size_t bands_done = 0;
    team.parallel_for(static_cast<std::size_t>(band_count), [&](std::size_t b) {
        if (canceled || control.canceled()) {
            canceled = true;
            return;
        }
        const int y0 = static_cast<int>(b) * kBandRows;
        const int y1 = std::min(scene.height, y0 + kBandRows);
        std::vector<double> depth;
        FaceShader shader(frame, result.image, depth);
        shader.begin_band(y0, y1);
        std::vector<Contour> contours(1);
        std::vector<EdgeCrossing> crossings;
#if defined(SHADELAB_HAVE_AVX2_KERNEL)
        const bool triangles = options.fill == FaceFill::kParity && FaceShader::has_avx2();
#endif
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
        for (std::uint32_t i = bin_size[b]; i < bin_size[b + 1]; ++i) {
            // A band of a huge scene can hold millions of faces: poll every 256.
            if ((i & 255u) == 0 && control.canceled()) {
                canceled = true;
                return;
            }
            const BinEntry& entry = bins[i];
            const ScreenFace& face = *entry.face;
#if defined(SHADELAB_HAVE_AVX2_KERNEL)
            // The usual face, an indexed triangle: its vertices gathered into fixed arrays.
            if (triangles && entry.v[0] != BinEntry::kNotTriangle) {
                shader.begin_triangle(face, phong ? world.face_normal[face.face] : glm::dvec3(0.0));
                glm::dvec3 ts[3];
                int tr[3];
                double ta[3 * kMaxAttributes];
                for (std::uint32_t k = 0; k < 3; ++k) gather(entry.v[k], k, ts, tr, ta);
                if (shader.triangle(ts, tr, ta, scene.width)) continue;
            }
#endif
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
                if (options.fill == FaceFill::kParity)
                    for (std::uint32_t k = 0; k < face.count; ++k)
                        fr[k] = vertex_first_row(fs[k], scene.height);
                std::copy_n(chunk.attr.begin() + static_cast<std::ptrdiff_t>(face.first * stride),
                            face.count * stride, fa.begin());
            }
            if (options.fill == FaceFill::kParity) {
#if defined(SHADELAB_HAVE_AVX2_KERNEL)
                if (triangles && face.count == 3 &&
                    shader.triangle(fs.data(), fr.data(), fa.data(), scene.width))
                    continue;
#endif
                if (face.count <= kMaxFaceRowEdges) {
                    walk_face_rows(fs, fr.data(), scene.width, scene.height, y0, y1,
                                   [&](int y, int x0, int x1, const EdgeCrossing& l,
                                       const EdgeCrossing& r) { shader.span(y, x0, x1, l, r); });
                } else {
                    Contour& contour = contours[0];
                    contour.clear();
                    for (const glm::dvec3& p : fs) contour.push_back({p.x, p.y});
                    parity_fill(contours, scene.width, scene.height, shader);
                }
            } else {
                // Spans are sorted by row; take the rows of this band.
                const RowSpan* spans = chunks[face.chunk].spans.data() + face.first_span;
                std::size_t s = 0;
                while (s < face.span_count) {
                    const int y = spans[s].y;
                    std::size_t j = s;
                    while (j < face.span_count && spans[j].y == y) ++j;
                    if (y >= y0 && y < y1) shade_seed_row(shader, spans + s, j - s, y, crossings);
                    s = j;
                }
            }
        }
        band_filled[b] = shader.filled_;
        band_shaded[b] = shader.shaded_;
        std::lock_guard lock(progress_mutex);
        ++bands_done;
        control.set_progress(kGeometryShare + (1.0 - kGeometryShare) *
                                                  static_cast<double>(bands_done) /
                                                  static_cast<double>(band_count));
    });
    if (canceled) return fail(ErrorCode::kCanceled, "canceled");
    for (int b = 0; b < band_count; ++b) {
        result.stats.pixels_filled += band_filled[static_cast<std::size_t>(b)];
        result.stats.pixels_shaded += band_shaded[static_cast<std::size_t>(b)];
    }
    control.set_progress(1.0);
    return result;
}

}  // namespace shadelab::core
