#pragma once
/// \file
/// Stage 5 of the renderer, span shading: the pixels of one face's spans within a band of rows.
/// Along a span the depth z and the shading attributes are interpolated linearly between the two
/// crossings that bound it, at each pixel centre: s = (i + 0.5 − xl) / (xr − xl), clamped to
/// [0, 1] (screen space, not perspective corrected, as the lecture's Gouraud and Phong methods
/// are). A pixel is written when its z is less than the depth buffer's (ties keep the earlier
/// face). The three shadings differ only in what a pixel's colour is:
///
/// - flat: the face's colour, lit once in the face stage;
/// - Gouraud: the interpolated vertex intensities (clamped at quantization);
/// - Phong: the interpolated position and normal, the normal renormalized (the face normal where
///   it is zero), lit by the illumination model at every pixel (the two- and four-lane paths
///   queue the pixels that pass the depth test and light them in full groups of lanes,
///   pipeline.h's PhongQueue; one lane lights each at once).
///
/// The pixel loops are written once over a lane type (span_loops.h); the render's Simd choice
/// (Frame::simd) picks the width: one lane (the reference), two, or four (render_avx2.cpp), all
/// giving the same bytes.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "core/image/image.h"
#include "core/raster/parity_fill.h"
#include "core/render/clip.h"
#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

/// Fills one face's spans within a band, interpolating depth and attributes. The face's vertices
/// are gathered into `screen()` / `attr()` first (a few per face), so the inner loops see one
/// layout whether the face was indexed or local.
class FaceShader final : public CrossingSink {
public:
    /// `depth`, `queue`, `batch`: the band's depth buffer, Phong queue and batch of Gouraud and
    /// flat rows (scratch owned by the caller, one per worker).
    FaceShader(const Frame& frame, Image8& image, std::vector<double>& depth, PhongQueue& queue,
               RowBatch& batch)
        : frame_(frame), image_(image), depth_(depth), queue_(queue), batch_(batch) {}

    /// Starts the band of rows [y0, y1): clears its depth buffer, Phong queue and row batch.
    void begin_band(int y0, int y1);
    /// Ends the band: shades the Gouraud and flat rows batched and lights the Phong pixels
    /// still queued (two- and four-lane paths).
    void end_band();
    /// Starts a face whose vertices the caller gathers into screen(), rows(), attr() (first
    /// shading the rows batched, which come before it).
    void begin_face(const ScreenFace& face, const glm::dvec3& face_normal);
    /// begin_face for a triangle whose vertices the caller keeps (triangle_avx2).
    void begin_triangle(const ScreenFace& face, const glm::dvec3& face_normal);
    std::vector<glm::dvec3>& screen() { return screen_; }
    /// vertex_first_row of each gathered vertex.
    std::vector<int>& rows() { return rows_; }
    std::vector<double>& attr() { return attr_; }

    /// CrossingSink: a span of the current face between two of its edges.
    void span(int y, int x0, int x1, const EdgeCrossing& left, const EdgeCrossing& right) override;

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
                      const std::array<double, kMaxAttributes>& ar);

    /// walk_face_rows + span() of a triangle (the band's usual face) in this band, four lanes at
    /// a time (render_avx2.cpp); the same crossings and spans bit for bit. s: the vertices (x, y
    /// px, z ndc), vrow their vertex_first_row, attr their attributes (stride each). False, with
    /// nothing drawn, when a vertex's x or y is not finite (walk_face_rows skips such edges).
    /// Gouraud and flat rows go to the row batch, shaded when it is full, by begin_face and
    /// end_band, or by flush_rows.
    bool triangle_avx2(const glm::dvec3* s, const int* vrow, const double* attr, int width);
    /// triangle_avx2 of an indexed triangle read straight from the vertex stage's and the
    /// world's arrays: vertices v[0..2] of the screen positions and first rows, and the
    /// attributes the shading interpolates (Gouraud: the vertices' intensities; Phong: their
    /// world positions and normals).
    bool indexed_triangle_avx2(const Vertices& vertices, const World& world,
                               const std::uint32_t* v, int width);
    /// Shades the Gouraud and flat rows batched (render_avx2.cpp), in order.
    void flush_rows();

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
    [[nodiscard]] int frame_width() const { return frame_.width; }

    std::int64_t filled_ = 0;  ///< pixels the fills produced
    std::int64_t shaded_ = 0;  ///< pixels that passed the depth test

private:
    friend struct FaceShaderAvx2;  // render_avx2.cpp

    const Frame& frame_;
    Image8& image_;
    std::vector<double>& depth_;
    PhongQueue& queue_;
    RowBatch& batch_;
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
/// The face's vertices and rows() are gathered; `scratch`: the worker's.
void shade_seed_row(FaceShader& shader, const RowSpan* spans, std::size_t count, int y,
                    BandScratch& scratch);

}  // namespace shadelab::core::pipeline
