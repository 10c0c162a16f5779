#include "core/transform/transform_step.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <numbers>

#include "core/common/check.h"

namespace shadelab::core {

namespace {

/// cos(k·15°) for k = 0..6, each the correctly rounded double of its exact value.
constexpr double kCos15[7] = {
    1.0,
    0.9659258262890683,  // (√6 + √2)/4
    0.8660254037844386,  // √3/2
    0.7071067811865476,  // √2/2
    0.5,
    0.25881904510252074,  // (√6 − √2)/4
    0.0,
};

/// cos(k·15°) for any k, by the symmetries of the cosine.
double cos_multiple_of_15(long long k) {
    long long r = k % 24;
    if (r < 0) r += 24;
    if (r <= 6) return kCos15[r];
    if (r <= 12) return -kCos15[12 - r];
    if (r <= 18) return -kCos15[r - 12];
    return kCos15[24 - r];
}

double signed_angle(double angle_rad, Handedness handedness) {
    return handedness == Handedness::kLeft ? -angle_rad : angle_rad;
}

}  // namespace

std::optional<long long> multiple_of_15_deg(double angle_rad) {
    constexpr double kStep = std::numbers::pi / 12.0;
    if (!std::isfinite(angle_rad) || std::fabs(angle_rad) > 1e12) return std::nullopt;
    const double q = std::nearbyint(angle_rad / kStep);
    const double tol = 1e-12 * std::max(1.0, std::fabs(angle_rad));
    if (std::fabs(angle_rad - q * kStep) > tol) return std::nullopt;
    return static_cast<long long>(q);
}

SinCos sin_cos(double angle_rad) {
    if (auto k = multiple_of_15_deg(angle_rad)) {
        // sin(θ) = cos(θ − 90°).
        return {cos_multiple_of_15(*k - 6), cos_multiple_of_15(*k)};
    }
    return {std::sin(angle_rad), std::cos(angle_rad)};
}

Rotate rotate_about(AxisKind axis, double angle_rad, std::optional<glm::dvec3> through) {
    SHADELAB_DCHECK(axis != AxisKind::kArbitrary);
    Rotate r;
    r.axis = axis;
    r.direction = axis == AxisKind::kX   ? glm::dvec3(1, 0, 0)
                  : axis == AxisKind::kY ? glm::dvec3(0, 1, 0)
                                         : glm::dvec3(0, 0, 1);
    r.angle_rad = angle_rad;
    r.through = through;
    return r;
}

Rotate rotate_about(glm::dvec3 direction, double angle_rad, std::optional<glm::dvec3> through) {
    Rotate r;
    r.axis = AxisKind::kArbitrary;
    r.direction = direction;
    r.angle_rad = angle_rad;
    r.through = through;
    return r;
}

// GLM matrices are indexed m[column][row]; the builders below write rows as in the textbook.

glm::dmat4 translate_matrix(glm::dvec3 offset) {
    glm::dmat4 m(1.0);
    m[3][0] = offset.x;
    m[3][1] = offset.y;
    m[3][2] = offset.z;
    return m;
}

glm::dmat4 scale_matrix(glm::dvec3 factors) {
    glm::dmat4 m(1.0);
    m[0][0] = factors.x;
    m[1][1] = factors.y;
    m[2][2] = factors.z;
    return m;
}

glm::dmat4 rotate_x_matrix(double angle_rad) {
    const auto [s, c] = sin_cos(angle_rad);
    glm::dmat4 m(1.0);
    m[1][1] = c;
    m[2][1] = -s;
    m[1][2] = s;
    m[2][2] = c;
    return m;
}

glm::dmat4 rotate_y_matrix(double angle_rad) {
    const auto [s, c] = sin_cos(angle_rad);
    glm::dmat4 m(1.0);
    m[0][0] = c;
    m[2][0] = s;
    m[0][2] = -s;
    m[2][2] = c;
    return m;
}

glm::dmat4 rotate_z_matrix(double angle_rad) {
    const auto [s, c] = sin_cos(angle_rad);
    glm::dmat4 m(1.0);
    m[0][0] = c;
    m[1][0] = -s;
    m[0][1] = s;
    m[1][1] = c;
    return m;
}

glm::dmat4 rodrigues_raw_matrix(glm::dvec3 u, double angle_rad) {
    const auto [s, c] = sin_cos(angle_rad);
    const double t = 1.0 - c;
    // Rows of cosθ·I + sinθ·[u]× + (1 − cosθ)·u·uᵀ, [u]× = [[0,−z,y],[z,0,−x],[−y,x,0]].
    const double r[3][3] = {
        {c + t * u.x * u.x, t * u.x * u.y - s * u.z, t * u.x * u.z + s * u.y},
        {t * u.y * u.x + s * u.z, c + t * u.y * u.y, t * u.y * u.z - s * u.x},
        {t * u.z * u.x - s * u.y, t * u.z * u.y + s * u.x, c + t * u.z * u.z},
    };
    glm::dmat4 m(1.0);
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) m[col][row] = r[row][col];
    return m;
}

glm::dmat4 rotate_axis_matrix(glm::dvec3 axis, double angle_rad) {
    // Divide by the largest component first so that tiny or huge axes neither underflow nor
    // overflow when squared.
    const double big = std::max({std::fabs(axis.x), std::fabs(axis.y), std::fabs(axis.z)});
    SHADELAB_DCHECK(big > 0.0);
    const glm::dvec3 v = axis / big;
    return rodrigues_raw_matrix(v / glm::length(v), angle_rad);
}

std::vector<TransformStep> expand(const TransformStep& step) {
    if (const auto* r = std::get_if<Rotate>(&step); r && r->through) {
        Rotate at_origin = *r;
        at_origin.through.reset();
        return {Translate{-*r->through}, at_origin, Translate{*r->through}};
    }
    return {step};
}

std::vector<TransformStep> expand(std::span<const TransformStep> steps) {
    std::vector<TransformStep> out;
    out.reserve(steps.size());
    for (const auto& s : steps) {
        auto e = expand(s);
        out.insert(out.end(), e.begin(), e.end());
    }
    return out;
}

glm::dmat4 step_matrix(const TransformStep& step, Handedness handedness) {
    if (const auto* t = std::get_if<Translate>(&step)) return translate_matrix(t->offset);
    if (const auto* s = std::get_if<Scale>(&step)) return scale_matrix(s->factors);
    const auto& r = std::get<Rotate>(step);
    const double a = signed_angle(r.angle_rad, handedness);
    glm::dmat4 rot;
    switch (r.axis) {
        case AxisKind::kX:
            rot = rotate_x_matrix(a);
            break;
        case AxisKind::kY:
            rot = rotate_y_matrix(a);
            break;
        case AxisKind::kZ:
            rot = rotate_z_matrix(a);
            break;
        case AxisKind::kArbitrary:
            rot = rotate_axis_matrix(r.direction, a);
            break;
    }
    if (!r.through) return rot;
    // About an axis through c: move c to the origin, rotate, move back.
    return translate_matrix(*r.through) * rot * translate_matrix(-*r.through);
}

glm::dmat4 compose(std::span<const TransformStep> steps, Handedness handedness) {
    glm::dmat4 m(1.0);
    // The first step acts first, so each later step multiplies from the left.
    for (const auto& s : steps) m = step_matrix(s, handedness) * m;
    return m;
}

glm::dmat4 to_convention(const glm::dmat4& m_column, Convention convention) {
    return convention == Convention::kRow ? glm::transpose(m_column) : m_column;
}

glm::dvec3 transform_point(const glm::dmat4& m_column, glm::dvec3 p) {
    const glm::dvec4 q = m_column * glm::dvec4(p, 1.0);
    return glm::dvec3(q);
}

}  // namespace shadelab::core
