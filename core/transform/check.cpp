#include "core/transform/check.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <iterator>
#include <limits>
#include <numbers>

namespace shadelab::core {

namespace {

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

/// Calls f(span of mistakes) for every combination of `size` elements of `pool`, in
/// lexicographic order of positions.
template <typename F>
void for_each_combination(const std::vector<Mistake>& pool, std::size_t size, F&& f) {
    if (size == 0 || size > pool.size()) return;
    std::vector<std::size_t> idx(size);
    for (std::size_t i = 0; i < size; ++i) idx[i] = i;
    std::vector<Mistake> pick(size);
    for (;;) {
        for (std::size_t i = 0; i < size; ++i) pick[i] = pool[idx[i]];
        f(std::span<const Mistake>(pick));
        // Next combination: bump the rightmost index that can move.
        std::size_t k = size;
        while (k > 0 && idx[k - 1] == pool.size() - size + (k - 1)) --k;
        if (k == 0) return;
        ++idx[k - 1];
        for (std::size_t j = k; j < size; ++j) idx[j] = idx[j - 1] + 1;
    }
}

int entries_total(const TransformProblem& p) { return 12 + (p.point ? 3 : 0); }

}  // namespace

std::string_view mistake_code(Mistake m) {
    switch (m) {
        case Mistake::kTransposed:
            return "transposed";
        case Mistake::kAngleSign:
            return "angle_sign";
        case Mistake::kRadiansForDegrees:
            return "radians_for_degrees";
        case Mistake::kTranslationOrder:
            return "translation_order";
        case Mistake::kAxisNotNormalized:
            return "axis_not_normalized";
        case Mistake::kInverse:
            return "inverse";
        case Mistake::kTranslationMisplaced:
            return "translation_misplaced";
        case Mistake::kThroughPointIgnored:
            return "through_point_ignored";
    }
    return "unknown";
}

std::string_view part_code(Part p) {
    switch (p) {
        case Part::kMatrixMissing:
            return "matrix_missing";
        case Part::kPointMissing:
            return "point_missing";
        case Part::kMatrixShape:
            return "matrix_shape";
        case Part::kPointShape:
            return "point_shape";
    }
    return "unknown";
}

bool informative_entry(int index, Convention convention) {
    if (index >= 16) return true;
    return convention == Convention::kColumn ? index / 4 != 3 : index % 4 != 3;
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
    const bool single_rotation =
        problem.steps.size() == 1 && std::holds_alternative<Rotate>(problem.steps[0]);
    TransformProblem p = problem;
    bool transpose = false, raw_axes = false, invert = false, misplace = false;
    bool order = false, ignore_centre = false;
    for (Mistake m : mistakes) {
        switch (m) {
            case Mistake::kTransposed:
                // The other convention's matrix; the point is the same point in either one.
                transpose = true;
                break;
            case Mistake::kAngleSign:
                if (!has_rotation) return std::nullopt;
                p.handedness =
                    p.handedness == Handedness::kRight ? Handedness::kLeft : Handedness::kRight;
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
                order = true;
                break;
            case Mistake::kAxisNotNormalized:
                if (!has_raw_axis) return std::nullopt;
                raw_axes = true;
                break;
            case Mistake::kInverse:
                // The inverse of one rotation is the rotation by −θ: that is angle_sign.
                if (single_rotation || problem.steps.empty()) return std::nullopt;
                invert = true;
                break;
            case Mistake::kTranslationMisplaced:
                misplace = true;
                break;
            case Mistake::kThroughPointIgnored:
                if (!has_through) return std::nullopt;
                for (auto& s : p.steps)
                    if (auto* r = std::get_if<Rotate>(&s)) r->through.reset();
                ignore_centre = true;
                break;
        }
    }
    // Both are about the same translations: one of them, not the two at once.
    if (order && ignore_centre) return std::nullopt;
    glm::dmat4 column =
        raw_axes ? compose_raw_axes(p.steps, p.handedness) : compose(p.steps, p.handedness);
    if (invert) {
        column = glm::inverse(column);
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                if (!std::isfinite(column[c][r])) return std::nullopt;  // a zero scale
    }
    NumericAnswer out{to_convention(column, p.convention), std::nullopt};
    if (p.point) out.point = transform_point(column, *p.point);
    if (misplace) {
        // The translation t (column form: the last column) moves to the other convention's place:
        // the last row in the column convention, the last column in the row convention.
        const glm::dvec3 t(column[3][0], column[3][1], column[3][2]);
        if (std::max({std::fabs(t.x), std::fabs(t.y), std::fabs(t.z)}) < 1e-12)
            return std::nullopt;
        glm::dmat4& m = out.matrix;  // GLM: m[col][row]
        for (int i = 0; i < 3; ++i) {
            if (p.convention == Convention::kColumn) {
                m[3][i] = 0.0;
                m[i][3] = t[i];
            } else {
                m[i][3] = 0.0;
                m[3][i] = t[i];
            }
        }
    }
    if (transpose) out.matrix = glm::transpose(out.matrix);
    return out;
}

std::optional<NumericAnswer> answer_with_mistake(const TransformProblem& problem, Mistake m) {
    return answer_with_mistakes(problem, std::span<const Mistake>(&m, 1));
}

std::vector<Mistake> applicable_mistakes(const TransformProblem& problem) {
    std::vector<Mistake> out;
    for (Mistake m : kAllMistakes)
        if (answer_with_mistake(problem, m)) out.push_back(m);
    return out;
}

CheckResult check_answer(const TransformProblem& problem, const NumericAnswer& reference,
                         const StudentAnswer& answer, double tolerance) {
    CheckResult out;
    if (answer.matrix_shape_wrong)
        out.parts.push_back(Part::kMatrixShape);
    else if (!answer.matrix)
        out.parts.push_back(Part::kMatrixMissing);
    if (problem.point) {
        if (answer.point_shape_wrong)
            out.parts.push_back(Part::kPointShape);
        else if (!answer.point)
            out.parts.push_back(Part::kPointMissing);
    }
    std::sort(out.parts.begin(), out.parts.end());
    const auto given = given_values(answer);
    for (const auto& [i, v] : given) {
        const double e = reference_value(reference, i);
        const double err = std::fabs(v - e);
        out.max_abs_error = std::max(out.max_abs_error, err);
        if (err > tolerance) out.wrong.push_back({i, e, v});
    }
    out.correct = out.parts.empty() && out.wrong.empty();
    if (out.wrong.empty()) return out;

    // The smallest combinations of applicable mistakes that reproduce every given entry.
    const std::vector<Mistake> pool = applicable_mistakes(problem);
    for (std::size_t size = 1; size <= kMaxMistakesCombined && out.explanations.empty(); ++size)
        for_each_combination(pool, size, [&](std::span<const Mistake> pick) {
            auto alt = answer_with_mistakes(problem, pick);
            if (alt && matches(*alt, given, tolerance))
                out.explanations.emplace_back(pick.begin(), pick.end());
        });
    for (Mistake m : kAllMistakes)
        for (const auto& e : out.explanations)
            if (std::find(e.begin(), e.end(), m) != e.end()) {
                out.diagnosis.push_back(m);
                break;
            }
    return out;
}

// ---- Credit ------------------------------------------------------------------------------------

namespace {

double deduction_of(const CreditRules& rules, std::string_view code, double def) {
    const auto it = rules.deductions.find(code);
    return it == rules.deductions.end() ? def : it->second;
}

/// The entries (indices) of the part a Part concerns.
std::vector<int> part_entries(Part p) {
    std::vector<int> out;
    if (p == Part::kMatrixMissing || p == Part::kMatrixShape)
        for (int i = 0; i < 16; ++i) out.push_back(i);
    else
        for (int i = 16; i < 19; ++i) out.push_back(i);
    return out;
}

/// The informative given entries that earn per_entry credit when `explanation` is charged: right
/// in the answer and, for every non-empty subset of the explanation, right in the reference
/// recomputed under it. `cancelled` receives those right in the answer but not under a subset.
std::vector<int> credited_entries(const TransformProblem& problem, const NumericAnswer& reference,
                                  const StudentAnswer& answer, double tolerance,
                                  const std::vector<Mistake>& explanation,
                                  std::vector<int>* cancelled) {
    std::vector<NumericAnswer> subsets;
    if (explanation.size() >= 2) {
        const std::size_t n = explanation.size();
        for (std::size_t mask = 1; mask < (std::size_t{1} << n); ++mask) {
            std::vector<Mistake> pick;
            for (std::size_t b = 0; b < n; ++b)
                if (mask & (std::size_t{1} << b)) pick.push_back(explanation[b]);
            if (auto alt = answer_with_mistakes(problem, pick)) subsets.push_back(*alt);
        }
    }
    std::vector<int> out;
    for (const auto& [i, v] : given_values(answer)) {
        if (!informative_entry(i, problem.convention)) continue;
        const double e = reference_value(reference, i);
        if (!within(e, v, tolerance)) continue;
        bool stays = true;
        for (const auto& s : subsets)
            if (!within(e, reference_value(s, i), tolerance)) stays = false;
        if (stays)
            out.push_back(i);
        else if (cancelled)
            cancelled->push_back(i);
    }
    return out;
}

}  // namespace

Credit grade(const TransformProblem& problem, const NumericAnswer& reference,
             const StudentAnswer& answer, const CheckResult& check, double tolerance,
             const CreditRules& rules) {
    Credit out;
    out.policy = rules.policy;
    out.entries_total = entries_total(problem);
    const double n = static_cast<double>(out.entries_total);

    // The explanation charged: per_mistake the cheapest, otherwise the one crediting the most
    // entries (the first on ties).
    std::size_t best = 0;
    std::vector<int> credited;
    std::vector<int> cancelled;
    if (check.explanations.empty()) {
        credited = credited_entries(problem, reference, answer, tolerance, {}, &cancelled);
    } else {
        double best_cost = std::numeric_limits<double>::infinity();
        std::size_t best_right = 0;
        for (std::size_t k = 0; k < check.explanations.size(); ++k) {
            std::vector<int> c;
            auto right = credited_entries(problem, reference, answer, tolerance,
                                          check.explanations[k], &c);
            double cost = 0.0;
            for (Mistake m : check.explanations[k])
                cost += deduction_of(rules, mistake_code(m), kDefaultMistakeDeduction);
            const bool better = rules.policy == CreditPolicy::kPerMistake
                                    ? cost < best_cost
                                    : (k == 0 || right.size() > best_right);
            if (better) {
                best = k;
                best_cost = cost;
                best_right = right.size();
                credited = std::move(right);
                cancelled = std::move(c);
            }
        }
        out.charged = check.explanations[best];
    }
    out.entries_right = static_cast<int>(credited.size());
    if (check.correct) {
        out.score = 1.0;
        return out;
    }

    // Wrong entries by kind: informative ones cost credit, fixed-row ones are only named.
    std::vector<int> wrong_informative, wrong_fixed;
    for (const auto& w : check.wrong)
        (informative_entry(w.index, problem.convention) ? wrong_informative : wrong_fixed)
            .push_back(w.index);

    auto part_share = [&](Part p) {
        return (p == Part::kMatrixMissing || p == Part::kMatrixShape ? 12.0 : 3.0) / n;
    };

    double total = 0.0;
    auto add = [&](Loss loss) {
        loss.points = std::clamp(std::min(loss.deduction, 1.0 - total), 0.0, 1.0);
        total += loss.points;
        out.lost.push_back(std::move(loss));
    };

    switch (rules.policy) {
        case CreditPolicy::kAllOrNothing: {
            Loss l{LossKind::kNotCorrect, std::nullopt, std::nullopt, 0.0, 1.0, {}};
            for (const auto& w : check.wrong) l.entries.push_back(w.index);
            add(std::move(l));
            break;
        }
        case CreditPolicy::kPerEntry: {
            for (Part p : check.parts)
                add({LossKind::kPart, std::nullopt, p, 0.0, part_share(p), part_entries(p)});
            if (!wrong_informative.empty())
                add({LossKind::kEntriesWrong, std::nullopt, std::nullopt, 0.0,
                     static_cast<double>(wrong_informative.size()) / n, wrong_informative});
            if (!cancelled.empty())
                add({LossKind::kEntriesCancelled, std::nullopt, std::nullopt, 0.0,
                     static_cast<double>(cancelled.size()) / n, cancelled});
            // What is left is exactly the credited share; rounding aside, total = 1 − right/N.
            total = 1.0 - static_cast<double>(credited.size()) / n;
            break;
        }
        case CreditPolicy::kPerMistake: {
            for (Part p : check.parts)
                add({LossKind::kPart, std::nullopt, p, 0.0,
                     deduction_of(rules, part_code(p), part_share(p)), part_entries(p)});
            if (!check.wrong.empty() && check.explanations.empty()) {
                add({LossKind::kEntriesWrong, std::nullopt, std::nullopt, 0.0, 1.0,
                     wrong_informative});
                break;
            }
            for (Mistake m : out.charged) {
                // The wrong entries this mistake changes on its own.
                Loss l{LossKind::kMistake, m, std::nullopt, 0.0,
                       deduction_of(rules, mistake_code(m), kDefaultMistakeDeduction), {}};
                if (auto alt = answer_with_mistake(problem, m))
                    for (const auto& w : check.wrong)
                        if (!within(w.expected, reference_value(*alt, w.index), tolerance))
                            l.entries.push_back(w.index);
                add(std::move(l));
            }
            break;
        }
    }
    if (!wrong_fixed.empty())
        out.lost.push_back(
            {LossKind::kFixedRowWrong, std::nullopt, std::nullopt, 0.0, 0.0, wrong_fixed});
    out.score = std::clamp(1.0 - total, 0.0, 1.0);
    return out;
}

}  // namespace shadelab::core
