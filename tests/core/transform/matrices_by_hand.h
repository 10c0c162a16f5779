#pragma once
// The textbook matrices written out by hand (Rodrigues' formula entry by entry, a translation's
// last column), for the tests of core/transform and api/transform to hold the code to: they use
// std and GLM only and never call the code under test, so they stay independent references.
// GLM matrices are indexed m[column][row].
#include <array>
#include <cmath>
#include <cstddef>
#include <glm/mat4x4.hpp>

namespace shadelab::testing {

/// The rotation by `a` radians about `u`, the axis used as is (not normalized).
inline glm::dmat4 rodrigues_by_hand(glm::dvec3 u, double a) {
    const double c = std::cos(a), s = std::sin(a), t = 1 - c;
    glm::dmat4 m(1.0);
    const double rows[3][3] = {
        {c + t * u.x * u.x, t * u.x * u.y - s * u.z, t * u.x * u.z + s * u.y},
        {t * u.x * u.y + s * u.z, c + t * u.y * u.y, t * u.y * u.z - s * u.x},
        {t * u.x * u.z - s * u.y, t * u.y * u.z + s * u.x, c + t * u.z * u.z}};
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) m[k][r] = rows[r][k];
    return m;
}

/// The translation by `t`.
inline glm::dmat4 translation_by_hand(glm::dvec3 t) {
    glm::dmat4 m(1.0);
    m[3] = glm::dvec4(t, 1.0);
    return m;
}

/// The 16 entries of `m` row by row, as an answer lists them.
inline std::array<double, 16> rows_of(const glm::dmat4& m) {
    std::array<double, 16> a{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) a[static_cast<std::size_t>(r * 4 + c)] = m[c][r];
    return a;
}

}  // namespace shadelab::testing
