#include "core/render/camera.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace shadelab::core {

std::optional<CameraProblem> validate(const Camera& camera) {
    using F = CameraProblem::Field;
    const glm::dvec3 forward = camera.target - camera.eye;
    const double forward_len = glm::length(forward);
    if (!(forward_len > 0.0) || !std::isfinite(forward_len))
        return CameraProblem{F::kTarget, "target must differ from eye"};
    const double up_len = glm::length(camera.up);
    if (!(up_len > 0.0) || !std::isfinite(up_len))
        return CameraProblem{F::kUp, "up must not be the zero vector"};
    // sin of the angle between up and the view direction; lookAt needs it well away from 0.
    const double sin_angle = glm::length(glm::cross(forward / forward_len, camera.up / up_len));
    if (!(sin_angle > 1e-9)) return CameraProblem{F::kUp, "up is parallel to the view direction"};
    if (camera.projection == Projection::kPerspective) {
        if (!(camera.near > 0.0))
            return CameraProblem{F::kNear, "near must be > 0 for a perspective camera"};
        if (!(camera.fov_y_rad > 0.0 && camera.fov_y_rad < std::numbers::pi))
            return CameraProblem{F::kFov, "fov_y_deg must be in (0, 180)"};
    } else if (!(camera.view_height > 0.0)) {
        return CameraProblem{F::kViewHeight, "view_height must be > 0"};
    }
    if (!(camera.far > camera.near)) return CameraProblem{F::kFar, "far must be greater than near"};
    return std::nullopt;
}

glm::dmat4 view_from_world(const Camera& camera) {
    return glm::lookAt(camera.eye, camera.target, camera.up);
}

glm::dmat4 clip_from_view(const Camera& camera, int width, int height) {
    const double aspect = static_cast<double>(width) / static_cast<double>(height);
    if (camera.projection == Projection::kPerspective)
        return glm::perspective(camera.fov_y_rad, aspect, camera.near, camera.far);
    const double half_h = 0.5 * camera.view_height;
    const double half_w = half_h * aspect;
    return glm::ortho(-half_w, half_w, -half_h, half_h, camera.near, camera.far);
}

}  // namespace shadelab::core
