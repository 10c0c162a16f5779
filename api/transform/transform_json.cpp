#include "api/transform/transform_json.h"

#include <cmath>
#include <numbers>

namespace shadelab::api {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

}  // namespace

std::optional<core::Rotate> read_rotation(const json& value, const std::string& pointer,
                                          Errors& errors) {
    ObjectReader r(value, pointer, errors);
    if (!r.valid()) return std::nullopt;
    bool ok = true;

    // Axis: a name or a vector.
    std::optional<core::Rotate> rot;
    const json* axis = r.require("axis");
    const auto angle_deg = r.number("angle_deg", -kMaxAngleDeg, kMaxAngleDeg);
    std::optional<glm::dvec3> through;
    if (r.has("through")) {
        through = r.vec3("through");
        if (!through) ok = false;
    } else {
        r.find("through");  // null reads as absent
    }
    if (!angle_deg) ok = false;
    const double angle_rad = angle_deg ? *angle_deg * kRadPerDeg : 0.0;
    if (!axis) {
        ok = false;
    } else if (axis->is_string()) {
        const auto& name = axis->get_ref<const std::string&>();
        if (name == "x")
            rot = core::rotate_about(core::AxisKind::kX, angle_rad, through);
        else if (name == "y")
            rot = core::rotate_about(core::AxisKind::kY, angle_rad, through);
        else if (name == "z")
            rot = core::rotate_about(core::AxisKind::kZ, angle_rad, through);
        else {
            errors.add(r.ptr("axis"), "must be \"x\", \"y\", \"z\" or [ax, ay, az], got \"" +
                                          name.substr(0, 32) + "\"");
            ok = false;
        }
    } else if (axis->is_array()) {
        auto v = read_vec3(*axis, r.ptr("axis"), errors, -kMaxCoordinate, kMaxCoordinate);
        if (!v) {
            ok = false;
        } else if (v->x == 0.0 && v->y == 0.0 && v->z == 0.0) {
            errors.add(r.ptr("axis"), "must not be the zero vector (an axis needs a direction)");
            ok = false;
        } else {
            rot = core::rotate_about(*v, angle_rad, through);
        }
    } else {
        errors.add(r.ptr("axis"),
                   "must be \"x\", \"y\", \"z\" or [ax, ay, az], got " + type_phrase(*axis));
        ok = false;
    }
    // finish() reports unknown keys; they also make this rotation invalid.
    for (auto it = value.begin(); it != value.end(); ++it)
        if (it.key() != "axis" && it.key() != "angle_deg" && it.key() != "through") ok = false;
    r.finish();
    if (!ok || !rot) return std::nullopt;
    return rot;
}

std::optional<core::TransformStep> read_transform_step(const json& value,
                                                       const std::string& pointer, Errors& errors) {
    if (!value.is_object()) {
        errors.add(pointer,
                   "must be an object with one of \"translate\", \"rotate\", \"scale\", "
                   "got " +
                       type_phrase(value));
        return std::nullopt;
    }
    if (value.size() != 1) {
        errors.add(pointer,
                   "must have exactly one key: \"translate\", \"rotate\" or \"scale\" "
                   "(one step per element), got " +
                       std::to_string(value.size()));
        return std::nullopt;
    }
    const auto it = value.begin();
    const std::string& key = it.key();
    const std::string p = pointer_join(pointer, key);
    if (key == "translate") {
        auto v = read_vec3(*it, p, errors, -kMaxCoordinate, kMaxCoordinate);
        if (!v) return std::nullopt;
        return core::Translate{*v};
    }
    if (key == "scale") {
        if (it->is_number()) {
            auto s = read_number(*it, p, errors, -kMaxCoordinate, kMaxCoordinate);
            if (!s) return std::nullopt;
            return core::Scale{glm::dvec3(*s)};
        }
        if (!it->is_array()) {
            errors.add(p, "must be a number or [sx, sy, sz], got " + type_phrase(*it));
            return std::nullopt;
        }
        auto v = read_vec3(*it, p, errors, -kMaxCoordinate, kMaxCoordinate);
        if (!v) return std::nullopt;
        return core::Scale{*v};
    }
    if (key == "rotate") {
        auto r = read_rotation(*it, p, errors);
        if (!r) return std::nullopt;
        return *r;
    }
    errors.add(p, "unknown transform (expected \"translate\", \"rotate\" or \"scale\")");
    return std::nullopt;
}

std::optional<std::vector<core::TransformStep>> read_transform_list(const json& value,
                                                                    const std::string& pointer,
                                                                    Errors& errors) {
    const json* arr = read_array(value, pointer, errors);
    if (!arr) return std::nullopt;
    if (arr->size() > kMaxTransformSteps) {
        errors.add_limit(pointer, "has " + std::to_string(arr->size()) +
                                      " steps, more than the limit of " +
                                      std::to_string(kMaxTransformSteps));
        return std::nullopt;
    }
    std::vector<core::TransformStep> steps;
    steps.reserve(arr->size());
    bool ok = true;
    for (std::size_t i = 0; i < arr->size(); ++i) {
        auto s = read_transform_step((*arr)[i], pointer_join(pointer, i), errors);
        if (s)
            steps.push_back(*s);
        else
            ok = false;
    }
    if (!ok) return std::nullopt;
    return steps;
}

}  // namespace shadelab::api
