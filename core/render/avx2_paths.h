#pragma once
/// \file
/// The renderer's four-lane (AVX2) loops, defined in render_avx2.cpp, the one source file compiled
/// with -mavx2: call them only when Frame::simd is Simd::kAvx2. Each computes, lane by lane, exactly what
/// the portable loop it replaces computes (the tests hold the paths to the same bytes), so they
/// are only faster. The signatures use no vector types, so this header needs no intrinsics.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "core/render/clip.h"
#include "core/render/pipeline.h"
#include "core/shading/illumination.h"

namespace shadelab::core::pipeline::avx2 {

/// Whether this build has the AVX2 loops (x86-64 with GCC or Clang).
#if defined(__x86_64__) && defined(__GNUC__)
inline constexpr bool kBuilt = true;
#else
inline constexpr bool kBuilt = false;
#endif

/// Whether the CPU running this process can run them.
bool cpu_has_avx2() noexcept;

/// color[k] = kernel(position[k], normal[k]) for k < 4, one lane each.
void light_four(const IlluminationKernel& kernel, const glm::dvec3* position,
                const glm::dvec3* normal, glm::dvec3* color);
/// The same for k < 8 on Lane8, one lane each.
void light_eight(const IlluminationKernel& kernel, const glm::dvec3* position,
                 const glm::dvec3* normal, glm::dvec3* color);
/// The same for k < 16 on Lane16 (the Phong queue's flush), one lane each.
void light_sixteen(const IlluminationKernel& kernel, const glm::dvec3* position,
                   const glm::dvec3* normal, glm::dvec3* color);

/// The vertex stage's loop for vertices [begin, end) four at a time, each lane the scalar
/// loop's operations: GLM's matrix product (m0·x + m1·y) + (m2·z + m3·1), the near/far test,
/// the divide by w, the viewport and vertex_first_row; screen and row are written for every
/// vertex (those outside near/far are never read). Returns the first vertex left to the
/// scalar loop.
std::size_t project_quads(const glm::dmat4& m, const glm::dvec3* position, const glm::dvec3* normal,
                          std::size_t begin, std::size_t end, double width_d, double height_d,
                          int height, glm::dvec3* screen, int* vertex_row, std::uint8_t* flags);

/// A row of the four-lane triangle walk (FaceShader::triangle_avx2): span [x0, x1) of row y
/// between crossings xl (edge kl, parameter tl) and xr (kr, tr); inv = 1 / (xr − xl).
struct TriangleRow {
    int y, x0, x1;
    double xl, xr, tl, tr;
    std::uint32_t kl, kr;
    double inv;
};

/// The rows of the triangle (s, vrow as triangle_avx2 takes them) in [y0, y1) that the
/// four-lane walk shades, its non-empty spans in row order: for tests holding the walk to
/// walk_face_rows. False when a vertex's x or y is not finite (nothing walked).
bool triangle_rows(const glm::dvec3* s, const int* vrow, int y0, int y1, int width,
                   std::vector<TriangleRow>& out);

/// span_loops.h's Gouraud span and queued Phong span on four lanes (da = ar − al), and the
/// Phong queue's flush.
std::int64_t gouraud_span4(const SpanRow& row, const std::array<double, kMaxAttributes>& al,
                           const std::array<double, kMaxAttributes>& da);
std::int64_t phong_span4(const SpanRow& row, const std::array<double, kMaxAttributes>& al,
                         const std::array<double, kMaxAttributes>& da,
                         const IlluminationKernel& kernel, const glm::dvec3& face_normal,
                         PhongQueue& queue);
void phong_flush4(PhongQueue& queue);

// ---- The geometry stages' loops (geometry_avx2.cpp) ----------------------------------------

/// build_world's vertex loop for vertices [begin, end) four at a time: world_position[v] =
/// GLM's m · (position[v], 1) and, unless `normal` is null, world_normal[v] =
/// normalized_or_zero(normal_from_model · normal[v]); zero_normal: whether a normal came out
/// zero. Returns the first vertex left to the scalar loop.
std::size_t transform_quads(const glm::dmat4& m, const glm::dmat3& normal_from_model,
                            const glm::dvec3* position, const glm::dvec3* normal,
                            std::size_t begin, std::size_t end, glm::dvec3* world_position,
                            glm::dvec3* world_normal, bool& zero_normal);

/// Four triangles' figures for the face stage: the Newell vector of each (newell_triangle),
/// which are degenerate (degenerate_newell), which wind backwards in pixels (the stage's
/// signed area below zero), which have a vertex whose screen y is NaN (bit t: triangle t), and
/// the AND of the vertex flags of each.
struct FaceQuad {
    alignas(32) double newell[3][4];  ///< component j of triangle t: newell[j][t]
    int degenerate = 0, back = 0, nan_y = 0;
    std::uint8_t flags[4] = {};
};

/// face_quad of the triangles idx[0..3), idx[3..6), idx[6..9), idx[9..12) (vertex numbers into
/// position, screen and flags; screen values of vertices outside near/far may be anything).
void face_quad(const glm::dvec3* position, const glm::dvec3* screen, const std::uint8_t* flags,
               const std::uint32_t* idx, FaceQuad& out);

/// Flat shading's point and normal of four faces: point[k] = sum[k] / count[k] (the centroid
/// from the sum of the vertices) and normal[k] = unit_face_normal(newell[k]).
void flat_quad(const glm::dvec3* sum, const double* count, const glm::dvec3* newell,
               glm::dvec3* point, glm::dvec3* normal);

}  // namespace shadelab::core::pipeline::avx2
