#pragma once
/// \file
/// Clipping of polygons against the near and far planes in homogeneous clip space
/// (Sutherland–Hodgman, Foley et al. 3.14 and 6.5.4): the near plane is z + w >= 0 and the far
/// plane w − z >= 0 in OpenGL's clip space. Clipping before the divide by w is what makes a face
/// that crosses the plane of the eye come out right: its part behind the eye (w < 0) would
/// otherwise project to the wrong side of the image. A face that crosses a plane is cut there,
/// new vertices interpolating every attribute linearly in clip space (which is linear in world
/// space), so positions, normals and colours stay on the face.

#include <array>
#include <cstddef>
#include <vector>

#include <glm/vec4.hpp>

namespace shadelab::core {

/// Up to six attributes carried through clipping and interpolated across the face.
inline constexpr std::size_t kMaxAttributes = 6;

/// A polygon vertex in clip space with its attributes.
struct ClipVertex {
    glm::dvec4 clip{0.0};
    std::array<double, kMaxAttributes> attr{};
};

/// True when every vertex is inside both planes (nothing to clip).
bool inside_near_far(const std::vector<ClipVertex>& polygon) noexcept;

/// Clips `polygon` against the near and far planes, `attributes` leading entries of attr
/// interpolated. The result may have fewer than three vertices (nothing left) or more than the
/// input (a concave face cut several times). `scratch` is reused storage.
void clip_near_far(std::vector<ClipVertex>& polygon, std::size_t attributes,
                   std::vector<ClipVertex>& scratch);

}  // namespace shadelab::core
