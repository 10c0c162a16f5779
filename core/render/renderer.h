#pragma once
/// \file
/// The renderer: a polygon pipeline of the lecture ("Реалистичные модели закраски") in software.
///
/// 1. World: vertices by world_from_model, normals by its cofactor matrix; face normals by
///    Newell's method; missing vertex normals are the normalized sum of the adjacent faces' unit
///    normals (a vertex whose sum is zero uses, at each corner, that face's normal).
/// 2. Vertices to clip space (GLM lookAt + perspective/ortho); Gouraud lights the vertices here.
/// 3. Faces: clipped against the near and far planes in clip space (cut, not dropped), divided by
///    w, mapped to pixels; back faces (clockwise in NDC, y up) dropped when culling; flat shading
///    lights the face once at its centroid (the mean of its vertices) with its Newell normal.
/// 4. Fill: each face is filled by the parity (even-odd) rule, and its depth and shading
///    attributes interpolated the scanline way: along the two edges bounding the span at the
///    scanline, then linearly along the span at each pixel centre (screen space, not perspective
///    corrected, as the lecture's Gouraud and Phong methods do). A depth buffer (z_ndc, less
///    wins, ties keep the earlier face) removes hidden surfaces. Phong interpolates positions and
///    normals, renormalizes and lights every pixel; Gouraud interpolates the vertex intensities
///    (unclamped; the clamp is at quantization).
///
/// Seed fill of faces (`FaceFill::kSeed`): a face's outline is rasterized into a mask (4-connected
/// for 8-connected fill, 8-connected for 4-connected) and seed filled from each parity-interior
/// pixel not yet reached; the face covers the filled pixels plus its outline, so it is the parity
/// face grown by its boundary pixels (adjacent faces overlap by their shared outline; the depth
/// test settles it). Attributes at a seed-filled pixel are those of the scanline interpolation at
/// its centre; outside the row's parity spans they are those at the nearest crossing of the row,
/// and on rows the face's edges do not cross, those of the nearest vertex.
///
/// Threads: every stage runs its items on the options' Executor (the server's one pool), or on a
/// pool of `threads` made for the render. Rows are cut into bands of a fixed height (independent
/// of the thread count); each band is drawn by one worker with all faces touching it, in scene
/// order, so the bytes never depend on how many threads ran.
///
/// Loops: the options' Simd picks the width of the pixel and vertex loops once per render (one
/// lane, two, four: core/shading/lanes.h); every width gives the same bytes.
///
/// The stages live in files of their own (README.md beside this file): world.h, vertex_stage.h,
/// face_stage.h, binning.h, rasterize.h with span_shading.h / span_loops.h.

#include "core/common/result.h"
#include "core/common/run_control.h"
#include "core/image/image.h"
#include "core/render/scene.h"

namespace shadelab::core {

/// The rendered image and the counts of what happened.
struct RenderResult {
    Image8 image;
    RenderStats stats;
};

/// Rows per band of the parallel fill stage.
inline constexpr int kBandRows = 16;

/// The loops a render asked for `requested` runs: kAuto is kAvx2 where this build and CPU have
/// it, else kSse2; kAvx2 without AVX2 is kSse2; kSse2 and kScalar are themselves.
Simd resolve_simd(Simd requested) noexcept;

/// Renders `scene`. Polls `control` between chunks of faces and bands of rows (kCanceled when it
/// asks to stop) and reports progress (fraction of faces prepared and bands drawn). Fails with
/// kInvalidArgument only when a precondition api should have checked is broken (bad camera,
/// material index, vertex index). Memory: the image, a double depth buffer, and the projected
/// faces.
Result<RenderResult> render(const Scene& scene, const RenderOptions& options,
                            RunControl& control);

}  // namespace shadelab::core
