#pragma once
/// \file
/// Checking a student's answer to a transform problem and naming the usual mistakes.
///
/// Teaching note. An answer is right when every entry it gives (the 16 of the matrix, the 3 of
/// the point) is within the tolerance of the reference. When it is not, the reference is
/// recomputed under each classic mistake — the other convention (the matrix transposed), the
/// angle's sign flipped (or the other handedness), the degree number taken as radians,
/// T(−c)·R·T(c) where T(c)·R·T(−c) was due (or a list multiplied in the reverse order), Rodrigues'
/// formula with the axis not normalized — and every mistake whose answer matches all the given
/// entries is named. When no single mistake matches, pairs of mistakes are tried and both of each
/// matching pair are named. A mistake that changes nothing for this problem (transposing a symmetric
/// matrix, normalizing a unit axis) is never named.

#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/transform/solution.h"

namespace shadelab::core {

/// What a student gave: the matrix (row-major, rows as written, in the problem's convention)
/// and/or the point. At least one should be present (the api requires it).
struct StudentAnswer {
    std::optional<std::array<double, 16>> matrix;
    std::optional<glm::dvec3> point;
};

/// The mistakes the checker recognises.
enum class Mistake {
    kTransposed,          ///< the other convention's matrix
    kAngleSign,           ///< the angle's sign flipped, or the other handedness
    kRadiansForDegrees,   ///< the degree number used as radians
    kTranslationOrder,    ///< T(−c)·R·T(c) for T(c)·R·T(−c), or the list in reverse order
    kAxisNotNormalized,   ///< Rodrigues with the raw axis
};

/// "transposed", "angle_sign", "radians_for_degrees", "translation_order", "axis_not_normalized".
std::string_view mistake_code(Mistake m);
/// One sentence for the student (English).
std::string_view mistake_message(Mistake m);

/// One given entry: index 0..15 is matrix (row, col) = (i / 4, i % 4), 16..18 the point's x, y, z.
struct EntryCheck {
    int index;
    double expected;
    double got;
};

struct CheckResult {
    bool correct = false;
    double score = 0.0;          ///< 1 when correct, else the fraction of given entries in tolerance
    double max_abs_error = 0.0;  ///< over the given entries
    std::vector<EntryCheck> wrong;     ///< given entries off by more than the tolerance
    std::vector<Mistake> diagnosis;    ///< empty when correct or when nothing known matches;
                                       ///< in the order of the Mistake enumeration
};

/// The reference's numbers under one mistake, or nullopt when the mistake does not apply to this
/// problem (no arbitrary axis to normalize, no rotation through a point, ...).
std::optional<NumericAnswer> answer_with_mistake(const TransformProblem& problem, Mistake m);
/// The same under several mistakes made together (each at most once); nullopt if any of them
/// does not apply.
std::optional<NumericAnswer> answer_with_mistakes(const TransformProblem& problem,
                                                  std::span<const Mistake> mistakes);

/// Checks `answer` against `reference` (the numbers of solve(problem)) with |got − expected| <=
/// tolerance per entry; diagnoses mistakes when it is not correct.
CheckResult check_answer(const TransformProblem& problem, const NumericAnswer& reference,
                         const StudentAnswer& answer, double tolerance);

}  // namespace shadelab::core
