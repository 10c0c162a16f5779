#pragma once
/// \file
/// The records the renderer's stages hand to one another (internal to core/render): the frame of
/// one render (options, lighting, one illumination kernel per material), the faces the face stage
/// keeps, the bins of the band stage, and the per-render arena those arrays live in.
///
/// World (world.h) -> vertex stage (vertex_stage.h) -> face stage (face_stage.h) -> binning
/// (binning.h) -> bands of rows, each face's spans shaded (rasterize.h, span_shading.h).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "core/image/image.h"
#include "core/raster/edge_walker.h"
#include "core/raster/parity_fill.h"
#include "core/render/clip.h"
#include "core/render/face_seed_fill.h"
#include "core/render/scene.h"
#include "core/render/world.h"
#include "core/shading/illumination.h"

namespace shadelab::core::pipeline {

/// Faces per work item of the face stage, vertices per work item of the vertex stage.
inline constexpr std::size_t kChunkFaces = 2048;
inline constexpr std::size_t kChunkVertices = 8192;
/// Bits of the per-vertex flags byte of the vertex stage.
inline constexpr std::uint8_t kInside = 1;     ///< inside the near and far planes
inline constexpr std::uint8_t kOwnNormal = 2;  ///< has a normal of its own (not zero)
/// Share of the progress figure for the geometry stages; the bands take the rest.
inline constexpr double kGeometryShare = 0.2;

/// What every stage reads of one render.
struct Frame {
    const Scene* scene = nullptr;
    const RenderOptions* options = nullptr;
    Lighting lighting;
    std::vector<IlluminationKernel> kernels;  ///< per material: illuminate(), inlined
    std::size_t stride = 0;  ///< attributes per vertex: flat 0, Gouraud 3 (colour), Phong 6
    int width = 0, height = 0;
    glm::dmat4 clip_from_world{1.0};
    /// The loops this render runs (resolve_simd of the options' choice: kAvx2, kSse2 or kScalar),
    /// chosen once, before the first stage.
    Simd simd = Simd::kScalar;
};

/// The vertex stage's output, one slot per World vertex.
struct Vertices {
    std::vector<glm::dvec3> screen;  ///< x, y px, z ndc (written for vertices inside near/far)
    std::vector<int> row;            ///< vertex_first_row of each screen vertex
    std::vector<std::uint8_t> flags;  ///< kInside | kOwnNormal of each vertex
    std::vector<glm::dvec3> color;   ///< Gouraud: the lit vertex (the vertices marked in drawn)
    std::vector<std::uint8_t> drawn;  ///< Gouraud: 1 for a vertex of a kept indexed face
    std::vector<std::uint32_t> material;  ///< Gouraud: the material of each vertex
};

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

/// A worker's scratch for the chunks of faces it prepares (face stage): a cut face's polygon,
/// its projected vertices and outline; flat shading's per drawn face vertex sum, vertex count
/// and Newell vector, then centroid, unit normal and colour. Reused from chunk to chunk.
struct FaceScratch {
    std::vector<ClipVertex> polygon, clip_scratch;
    std::vector<glm::dvec3> projected;
    Contour outline;
    std::vector<glm::dvec3> flat_sum, flat_newell, flat_point, flat_normal, flat_color;
    std::vector<double> flat_count;
};

/// The bands' faces: band b's are bins[start[b]] .. bins[start[b + 1] - 1], in scene order.
struct Bins {
    std::vector<std::uint32_t> start;
    std::vector<BinEntry> bins;
    std::vector<std::uint32_t> chunk_band;  ///< binning's scratch: per (chunk, band) a count, then a slot
};

/// Phong pixels of the two- and four-lane paths that passed the depth test and wait to be lit:
/// their interpolated position p and normal n, not yet renormalized, one array per coordinate,
/// and where their bytes go, in the order the spans wrote their depths; their faces' normals
/// (the fallback where n is zero) as runs: entries face_first[r] .. face_first[r + 1] − 1 (the
/// last run to count − 1) are of a face with normal face[r]. The illumination model runs over
/// them kWidth entries at a time, so every lane of a group is a pixel even when the spans are
/// a few pixels long (the 200k sphere's are about 2), and the colours are written in queue
/// order, so a pixel queued twice takes the later colour, as in the immediate loop. One
/// material's kernel at a time (a face of another material lights the queue first).
struct PhongQueue {
    static constexpr int kCapacity = 128;
    static constexpr int kSlack = 4;  ///< a group of lanes is stored whole before compaction
    alignas(32) double p[3][kCapacity + kSlack] = {};
    alignas(32) double n[3][kCapacity + kSlack] = {};
    std::uint8_t* pixel[kCapacity + kSlack] = {};
    /// Every run but the last holds an entry, so there are at most count + 1.
    glm::dvec3 face[kCapacity + kSlack + 1] = {};
    int face_first[kCapacity + kSlack + 1] = {};
    int faces = 0;
    const IlluminationKernel* kernel = nullptr;
    double gamma = 1.0;
    int count = 0;

    /// The entries queued from now on are of a face with normal f (a run goes on while the
    /// normal's bits are the same).
    void start_face(const glm::dvec3& f) {
        if (faces != 0 && std::memcmp(&face[faces - 1], &f, sizeof f) == 0) return;
        if (faces == 0 || face_first[faces - 1] != count) ++faces;  // else the empty run is reused
        face[faces - 1] = f;
        face_first[faces - 1] = count;
    }
    /// Empties the queue (its kernel stays).
    void clear() { count = faces = 0; }
};

/// Gouraud and flat rows of the four-lane triangle walk (render_avx2.cpp) waiting to be shaded,
/// so that the walk of many triangles (divisions, a chain of dependent operations per face)
/// runs back to back, the faces overlapping in the CPU, and then their pixels: per slot (a
/// row of a group of four, stored whole) the span, the left crossing and 1 / (xr − xl), the
/// pixel centres x0 + 0.5 and x1 + 0.5, depth and colour at the left crossing (v: z, r, g, b)
/// and their differences to the right one (d), the row, flat's colour (r | g << 8 | b << 16);
/// `row`: the slots of the rows with pixels, in the walk's order (the order they are shaded
/// in, so every pixel sees the depth test it would see shaded at once).
struct RowBatch {
    static constexpr int kSlots = 64;  ///< a multiple of four
    alignas(32) double xl[kSlots], inv[kSlots], c0[kSlots], c1[kSlots];
    alignas(32) double v[4][kSlots], d[4][kSlots];
    alignas(16) int x0[kSlots], x1[kSlots], y[kSlots], flat[kSlots];
    alignas(16) int row[kSlots + 4];  ///< + 4: a group's four slot numbers are stored whole
    int slots = 0, rows = 0;
};

/// A worker's scratch for the bands it draws: the band's depth buffer; a seed-filled face's
/// edges and a row's crossings; the Phong queue; the Gouraud and flat rows waiting. Reused
/// from band to band.
struct BandScratch {
    RowBatch rows;
    PhongQueue phong;
    std::vector<double> depth;
    std::vector<ScanEdge> edges;
    std::vector<ActiveEdge> active;
    std::vector<EdgeCrossing> crossings;
};

/// One row's span of a face and where it is drawn.
struct SpanRow {
    int x0, x1;            ///< pixels [x0, x1)
    double xl, inv_width;  ///< left crossing, 1 / (xr − xl) (0 for an empty width)
    double zl, dz;         ///< depth at xl, zr − zl
    double* depth;         ///< the row of the band's depth buffer
    std::uint8_t* rgb;     ///< the row of the image
    double gamma;
};

/// The arrays of one render (RenderArena holds them from one render to the next).
struct Scratch {
    World world;
    Vertices vertices;
    std::vector<Chunk> chunks;
    Bins bins;
    std::vector<FaceScratch> faces;  ///< one per executor worker
    std::vector<BandScratch> bands;  ///< one per executor worker

    [[nodiscard]] std::size_t bytes() const;
};

/// core::quantize, inlined for the per-pixel loops: for gamma 1 and v in (0, 1),
/// floor(255·v + 0.5) is the truncation of the positive 255·v + 0.5 (a test checks the two agree).
inline std::uint8_t q(double v, double gamma) {
    if (gamma != 1.0) return quantize(v, gamma);
    if (!(v > 0.0)) return 0;
    if (v >= 1.0) return 255;
    return static_cast<std::uint8_t>(static_cast<int>(255.0 * v + 0.5));
}

inline Rgb8 to_rgb8(const glm::dvec3& c, double gamma) {
    return {q(c.r, gamma), q(c.g, gamma), q(c.b, gamma)};
}

}  // namespace shadelab::core::pipeline
