#include "core/transform/check.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

namespace shadelab::core {

namespace {

constexpr Mistake kAllMistakes[] = {Mistake::kTransposed, Mistake::kAngleSign,
                                    Mistake::kRadiansForDegrees, Mistake::kTranslationOrder,
                                    Mistake::kAxisNotNormalized};

/// The composite of `steps` (column form) with Rodrigues on the raw axes.
glm::dmat4 compose_raw_axes(const std::vector<TransformStep>& steps, Handedness handedness) {
    glm::dmat4 m(1.0);
    for (const auto& s : steps) {
        const auto* r = std::get_if<Rotate>(&s);
        if (!r || r->axis != AxisKind::kArbitrary) {
            m = step_matrix(s, handedness) * m;
            continue;
        }
        const double a = handedness == Handedness::kLeft ? -r->angle_rad : r->angle_rad;
        glm::dmat4 rot = rodrigues_raw_matrix(r->direction, a);
        if (r->through) rot = translate_matrix(*r->through) * rot * translate_matrix(-*r->through);
        m = rot * m;
    }
    return m;
}

NumericAnswer numeric_from_column(const TransformProblem& p, const glm::dmat4& column) {
    NumericAnswer out{to_convention(column, p.convention), std::nullopt};
    if (p.point) out.point = transform_point(column, *p.point);
    return out;
}

/// The entries of `a` the student gave, in the checker's index order.
std::vector<std::pair<int, double>> given_values(const StudentAnswer& a) {
    std::vector<std::pair<int, double>> out;
    if (a.matrix)
        for (int i = 0; i < 16; ++i) out.emplace_back(i, (*a.matrix)[static_cast<std::size_t>(i)]);
    if (a.point)
        for (int i = 0; i < 3; ++i) out.emplace_back(16 + i, (*a.point)[i]);
    return out;
}

/// The reference value for index i, or NaN when the reference has no point.
double reference_value(const NumericAnswer& r, int i) {
    if (i < 16) return entry(r.matrix, i / 4, i % 4);
    return r.point ? (*r.point)[i - 16] : std::numeric_limits<double>::quiet_NaN();
}

bool within(double expected, double got, double tolerance) {
    return std::fabs(got - expected) <= tolerance;
}

bool matches(const NumericAnswer& r, const std::vector<std::pair<int, double>>& given,
             double tolerance) {
    for (const auto& [i, v] : given)
        if (!within(reference_value(r, i), v, tolerance)) return false;
    return true;
}

}  // namespace

std::string_view mistake_code(Mistake m) {
    switch (m) {
        case Mistake::kTransposed: return "transposed";
        case Mistake::kAngleSign: return "angle_sign";
        case Mistake::kRadiansForDegrees: return "radians_for_degrees";
        case Mistake::kTranslationOrder: return "translation_order";
        case Mistake::kAxisNotNormalized: return "axis_not_normalized";
    }
    return "unknown";
}

std::string_view mistake_message(Mistake m) {
    switch (m) {
        case Mistake::kTransposed:
            return "the matrix is the transpose of the expected one: it is written in the other "
                   "convention (column vectors p' = M·p vs row vectors p' = p·M)";
        case Mistake::kAngleSign:
            return "the answer is the rotation by the opposite angle: check the sign of sin "
                   "(positive angles turn counter-clockwise seen from the axis' positive end, "
                   "right-handed)";
        case Mistake::kRadiansForDegrees:
            return "the angle was used in radians although it is given in degrees: convert "
                   "θ·π/180 first";
        case Mistake::kTranslationOrder:
            return "the translations are composed in the wrong order: about an axis through c "
                   "the column form is T(c)·R·T(−c) (row form T(−c)·R·T(c)), and a list acts "
                   "first element first";
        case Mistake::kAxisNotNormalized:
            return "the rotation axis was not normalized: Rodrigues' formula needs the unit "
                   "vector u/|u|";
    }
    return "";
}

std::optional<NumericAnswer> answer_with_mistakes(const TransformProblem& problem,
                                                  std::span<const Mistake> mistakes) {
    bool has_rotation = false, has_through = false, has_raw_axis = false;
    std::size_t translations = 0;
    for (const auto& s : problem.steps) {
        if (std::holds_alternative<Translate>(s)) ++translations;
        const auto* r = std::get_if<Rotate>(&s);
        if (!r) continue;
        has_rotation = true;
        if (r->through && *r->through != glm::dvec3(0.0)) has_through = true;
        if (r->axis == AxisKind::kArbitrary && std::fabs(glm::length(r->direction) - 1.0) > 1e-12)
            has_raw_axis = true;
    }
    TransformProblem p = problem;
    bool transpose = false, raw_axes = false;
    for (Mistake m : mistakes) {
        switch (m) {
            case Mistake::kTransposed:
                // The other convention's matrix; the point is the same point in either one.
                transpose = true;
                break;
            case Mistake::kAngleSign:
                if (!has_rotation) return std::nullopt;
                p.handedness = p.handedness == Handedness::kRight ? Handedness::kLeft
                                                                  : Handedness::kRight;
                break;
            case Mistake::kRadiansForDegrees:
                if (!has_rotation) return std::nullopt;
                for (auto& s : p.steps)
                    if (auto* r = std::get_if<Rotate>(&s)) r->angle_rad *= 180.0 / std::numbers::pi;
                break;
            case Mistake::kTranslationOrder:
                if (has_through) {
                    // T(−c)·R·T(c) is the rotation about the parallel axis through −c.
                    for (auto& s : p.steps)
                        if (auto* r = std::get_if<Rotate>(&s); r && r->through)
                            r->through = -*r->through;
                } else if (translations > 0 && problem.steps.size() > 1) {
                    std::reverse(p.steps.begin(), p.steps.end());
                } else {
                    return std::nullopt;
                }
                break;
            case Mistake::kAxisNotNormalized:
                if (!has_raw_axis) return std::nullopt;
                raw_axes = true;
                break;
        }
    }
    const glm::dmat4 column =
        raw_axes ? compose_raw_axes(p.steps, p.handedness) : compose(p.steps, p.handedness);
    NumericAnswer out = numeric_from_column(p, column);
    if (transpose) out.matrix = glm::transpose(out.matrix);
    return out;
}

std::optional<NumericAnswer> answer_with_mistake(const TransformProblem& problem, Mistake m) {
    return answer_with_mistakes(problem, std::span<const Mistake>(&m, 1));
}

CheckResult check_answer(const TransformProblem& problem, const NumericAnswer& reference,
                         const StudentAnswer& answer, double tolerance) {
    CheckResult out;
    const auto given = given_values(answer);
    std::size_t good = 0;
    for (const auto& [i, v] : given) {
        const double e = reference_value(reference, i);
        const double err = std::fabs(v - e);
        out.max_abs_error = std::max(out.max_abs_error, err);
        if (err <= tolerance) ++good;
        else out.wrong.push_back({i, e, v});
    }
    out.correct = !given.empty() && out.wrong.empty();
    out.score = out.correct ? 1.0
                : given.empty()
                    ? 0.0
                    : static_cast<double>(good) / static_cast<double>(given.size());
    if (out.correct || given.empty()) return out;

    // Recompute under each mistake; name those that explain every given entry.
    for (Mistake m : kAllMistakes) {
        auto alt = answer_with_mistake(problem, m);
        if (alt && matches(*alt, given, tolerance)) out.diagnosis.push_back(m);
    }
    if (!out.diagnosis.empty()) return out;
    // No single mistake explains the answer: try two at once (the other convention and a sign
    // flip, say) and name both of every pair that does.
    bool named[std::size(kAllMistakes)] = {};
    for (std::size_t i = 0; i < std::size(kAllMistakes); ++i)
        for (std::size_t j = i + 1; j < std::size(kAllMistakes); ++j) {
            const Mistake pair[2] = {kAllMistakes[i], kAllMistakes[j]};
            auto alt = answer_with_mistakes(problem, pair);
            if (alt && matches(*alt, given, tolerance)) named[i] = named[j] = true;
        }
    for (std::size_t i = 0; i < std::size(kAllMistakes); ++i)
        if (named[i]) out.diagnosis.push_back(kAllMistakes[i]);
    return out;
}

}  // namespace shadelab::core
