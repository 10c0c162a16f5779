#pragma once
// A student's mistaken answers to a rotation problem, built by hand from the textbook formulas
// (Rodrigues written out, T(c)·R·T(−c) multiplied explicitly), independently of the checker's
// own recomputation: the reference the generator and credit tests hold the service to.
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/core/transform/matrices_by_hand.h"

namespace shadelab::testing {

/// One rotation problem as the generator writes it: {"point", "rotation": {"axis", "angle_deg",
/// "through"?}}, column convention, right-handed.
struct HandProblem {
    glm::dvec3 axis;  ///< as given (x, y, z as unit vectors)
    bool arbitrary = false;
    double angle_deg = 0;
    std::optional<glm::dvec3> centre;
    glm::dvec3 point;

    static HandProblem from_request(const nlohmann::json& r) {
        HandProblem h;
        const auto& rot = r.at("rotation");
        const auto& axis = rot.at("axis");
        if (axis.is_string()) {
            const std::string a = axis.get<std::string>();
            h.axis = a == "x" ? glm::dvec3(1, 0, 0) : a == "y" ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
        } else {
            h.axis = {axis[0].get<double>(), axis[1].get<double>(), axis[2].get<double>()};
            h.arbitrary = true;
        }
        h.angle_deg = rot.at("angle_deg").get<double>();
        if (rot.contains("through"))
            h.centre = glm::dvec3(rot["through"][0].get<double>(), rot["through"][1].get<double>(),
                                  rot["through"][2].get<double>());
        const auto& p = r.at("point");
        h.point = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
        return h;
    }
};

/// The codes a hand-built answer can carry (the checker's names).
inline const std::vector<std::string> kHandCodes = {
    "transposed",          "angle_sign",            "radians_for_degrees", "translation_order",
    "axis_not_normalized", "translation_misplaced", "through_point_ignored"};

/// An answer: 16 entries row-major and the point.
struct HandAnswer {
    std::array<double, 16> rows{};
    glm::dvec3 point{0.0};
};

/// True when `code` changes the answer of `h` at all (applies to it).
inline bool hand_applies(const HandProblem& h, const std::string& code) {
    const bool off_axis_centre =
        h.centre && glm::length(glm::cross(glm::normalize(h.axis), *h.centre)) > 1e-9;
    if (code == "axis_not_normalized") return h.arbitrary && std::fabs(glm::length(h.axis) - 1) > 1e-12;
    if (code == "translation_order" || code == "through_point_ignored" ||
        code == "translation_misplaced")
        return off_axis_centre;
    return true;
}

/// The answer of `h` with the mistakes `codes` (a set of kHandCodes), or nullopt when the set
/// cannot be made (a mistake that does not apply; the order and the ignored centre together;
/// the translation misplaced when nothing is translated).
inline std::optional<HandAnswer> hand_answer(const HandProblem& h, const std::set<std::string>& codes) {
    for (const auto& c : codes)
        if (!hand_applies(h, c)) return std::nullopt;
    if (codes.count("translation_order") && codes.count("through_point_ignored")) return std::nullopt;
    double a = h.angle_deg * std::numbers::pi / 180.0;
    if (codes.count("radians_for_degrees")) a = h.angle_deg;
    if (codes.count("angle_sign")) a = -a;
    const glm::dvec3 u = codes.count("axis_not_normalized") ? h.axis : glm::normalize(h.axis);
    const glm::dmat4 r = rodrigues_by_hand(u, a);
    glm::dmat4 m = r;
    if (h.centre && !codes.count("through_point_ignored")) {
        const glm::dvec3 c = *h.centre;
        m = codes.count("translation_order")
                ? translation_by_hand(-c) * r * translation_by_hand(c)
                : translation_by_hand(c) * r * translation_by_hand(-c);
    }
    HandAnswer out;
    out.point = glm::dvec3(m * glm::dvec4(h.point, 1.0));
    if (codes.count("translation_misplaced")) {
        const glm::dvec3 t(m[3][0], m[3][1], m[3][2]);
        if (glm::length(t) < 1e-12) return std::nullopt;
        for (int i = 0; i < 3; ++i) {
            m[3][i] = 0.0;  // last column
            m[i][3] = t[i];  // bottom row
        }
    }
    if (codes.count("transposed")) m = glm::transpose(m);
    out.rows = rows_of(m);
    return out;
}

/// Largest entry difference of two answers (matrix entries and, with `with_point`, the point).
inline double hand_distance(const HandAnswer& a, const HandAnswer& b, bool with_point) {
    double d = 0;
    for (std::size_t i = 0; i < 16; ++i) d = std::max(d, std::fabs(a.rows[i] - b.rows[i]));
    if (with_point)
        for (int i = 0; i < 3; ++i) d = std::max(d, std::fabs(a.point[i] - b.point[i]));
    return d;
}

/// Every set of up to `max_size` hand codes that applies to `h`, the empty set first.
inline std::vector<std::set<std::string>> hand_sets(const HandProblem& h, std::size_t max_size) {
    std::vector<std::set<std::string>> out{{}};
    const std::size_t n = kHandCodes.size();
    for (std::size_t mask = 1; mask < (std::size_t{1} << n); ++mask) {
        std::set<std::string> s;
        for (std::size_t b = 0; b < n; ++b)
            if (mask & (std::size_t{1} << b)) s.insert(kHandCodes[b]);
        if (s.size() > max_size || !hand_answer(h, s)) continue;
        out.push_back(s);
    }
    return out;
}

}  // namespace shadelab::testing
