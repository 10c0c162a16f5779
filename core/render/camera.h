#pragma once
/// \file
/// The look-at camera and the projections of the v1 API: a right-handed world, GLM's lookAt view
/// (the camera looks down −z of view space, y up), perspective (vertical field of view) or
/// parallel (orthographic, `view_height` world units over the image height) projection to
/// OpenGL clip space (z_ndc in [−1, 1], near plane at −1), and the viewport
/// px = (x_ndc + 1) / 2 · width, py = (1 − y_ndc) / 2 · height.

#include <optional>
#include <string>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace shadelab::core {

enum class Projection { kPerspective, kParallel };

/// A look-at camera in world space. Angles in radians here (api converts degrees).
struct Camera {
    Projection projection = Projection::kPerspective;
    glm::dvec3 eye{0.0, 0.0, 5.0};
    glm::dvec3 target{0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fov_y_rad = 0.7853981633974483;  ///< perspective: vertical field of view, (0, π)
    double view_height = 2.0;               ///< parallel: world units over the image height, > 0
    double near = 0.1;                      ///< perspective: > 0; parallel: any, < far
    double far = 1000.0;
};

/// Which camera field makes the camera unusable, and why.
struct CameraProblem {
    enum class Field { kTarget, kUp, kNear, kFar, kFov, kViewHeight } field;
    std::string message;
};

/// nullopt when `camera` defines a view: eye != target, up not zero nor parallel to the view
/// direction, near/far and the field of view (or view height) in range.
std::optional<CameraProblem> validate(const Camera& camera);

/// view_from_world (GLM lookAt). Precondition: validate(camera) is nullopt.
glm::dmat4 view_from_world(const Camera& camera);
/// clip_from_view for an image of aspect width / height.
glm::dmat4 clip_from_view(const Camera& camera, int width, int height);

}  // namespace shadelab::core
