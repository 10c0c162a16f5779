#pragma once
/// \file
/// Checking a student's answer to a transform problem, naming the usual mistakes, and the credit
/// an answer earns under a stated policy.
///
/// Teaching note. An answer is right when it gives every part the problem asks for (the 4x4
/// matrix always, the image of the point when the problem has one) and every entry is within the
/// tolerance of the reference. When it is not, the reference is recomputed under the classic
/// mistakes — the other convention (the matrix transposed), the angle's sign flipped (or the
/// other handedness), the degree number taken as radians, T(−c)·R·T(c) where T(c)·R·T(−c) was due
/// (or a list multiplied in the reverse order), Rodrigues' formula with the axis not normalized,
/// the inverse of the whole transform, the translation in the other convention's place, the
/// centre of the rotation ignored — alone and in every combination of up to three. The smallest
/// combinations that reproduce every given entry are the diagnosis. A mistake that changes
/// nothing for this problem (transposing a symmetric matrix, normalizing a unit axis) is never
/// named, since a smaller combination without it explains the answer as well.
///
/// Credit (`grade`). N, the entries that carry information, is the 12 matrix entries outside the
/// fixed homogeneous row (the bottom row in the column convention, the last column in the row
/// convention) plus the point's 3 when the problem has one. all_or_nothing: 1 or 0. per_entry: the
/// share of the N entries that are right — and, when the diagnosis names several mistakes, stay
/// right under every non-empty subset of them, so that an entry right only because two mistakes
/// cancel earns nothing. per_mistake: 1 minus a deduction per diagnosed code. With these rules
/// more recognised mistakes never score more than fewer of the same kinds, in every policy: if
/// the diagnosis of answer X is a subset of that of answer Y, Y scores at most what X scores.

#include <array>
#include <glm/vec3.hpp>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/transform/solution.h"

namespace shadelab::core {

/// What a student gave: the matrix (row-major, rows as written, in the problem's convention)
/// and/or the point. A part given in another shape (3x3, a point of 4) has its flag set and no
/// value; a part not given has neither.
struct StudentAnswer {
    std::optional<std::array<double, 16>> matrix;
    std::optional<glm::dvec3> point;
    bool matrix_shape_wrong = false;
    bool point_shape_wrong = false;
};

/// The mistakes the checker recognises, in the order diagnoses list them.
enum class Mistake {
    kTransposed,           ///< the other convention's matrix
    kAngleSign,            ///< the angle's sign flipped, or the other handedness
    kRadiansForDegrees,    ///< the degree number used as radians
    kTranslationOrder,     ///< T(−c)·R·T(c) for T(c)·R·T(−c), or the list in reverse order
    kAxisNotNormalized,    ///< Rodrigues with the raw axis
    kInverse,              ///< the inverse of the whole transform (not for a single rotation)
    kTranslationMisplaced, ///< the translation where the other convention puts it
    kThroughPointIgnored,  ///< the rotation about the parallel axis through the origin
};

inline constexpr std::array<Mistake, 8> kAllMistakes = {
    Mistake::kTransposed,         Mistake::kAngleSign,         Mistake::kRadiansForDegrees,
    Mistake::kTranslationOrder,   Mistake::kAxisNotNormalized, Mistake::kInverse,
    Mistake::kTranslationMisplaced, Mistake::kThroughPointIgnored};

/// "transposed", "angle_sign", "radians_for_degrees", "translation_order", "axis_not_normalized",
/// "inverse", "translation_misplaced", "through_point_ignored".
std::string_view mistake_code(Mistake m);

/// A part of the answer that is absent or of the wrong shape.
enum class Part { kMatrixMissing, kPointMissing, kMatrixShape, kPointShape };

/// "matrix_missing", "point_missing", "matrix_shape", "point_shape".
std::string_view part_code(Part p);

/// Most mistakes combined in one explanation.
inline constexpr std::size_t kMaxMistakesCombined = 3;

/// One given entry: index 0..15 is matrix (row, col) = (i / 4, i % 4), 16..18 the point's x, y, z.
struct EntryCheck {
    int index;
    double expected;
    double got;
};

/// True when entry `index` carries information: not in the fixed homogeneous row (row 3 in the
/// column convention, column 3 in the row convention). Point entries always do.
bool informative_entry(int index, Convention convention);

struct CheckResult {
    bool correct = false;          ///< every part given in shape, every entry within tolerance
    double max_abs_error = 0.0;    ///< over the given entries (0 when none)
    std::vector<EntryCheck> wrong; ///< given entries off by more than the tolerance, index order
    std::vector<Part> parts;       ///< missing or mis-shaped parts, in enumeration order
    /// The smallest combinations of mistakes that reproduce every given entry (each in
    /// enumeration order); empty when nothing is wrong among the given entries or nothing known
    /// explains them.
    std::vector<std::vector<Mistake>> explanations;
    std::vector<Mistake> diagnosis;  ///< the codes of all explanations, in enumeration order
};

/// The reference's numbers under several mistakes made together (each at most once), or nullopt
/// when one of them does not apply to this problem (no arbitrary axis to normalize, no centre to
/// ignore, the inverse of a single rotation, which is its angle_sign) or two exclude each other
/// (translation_order with through_point_ignored).
std::optional<NumericAnswer> answer_with_mistakes(const TransformProblem& problem,
                                                  std::span<const Mistake> mistakes);
std::optional<NumericAnswer> answer_with_mistake(const TransformProblem& problem, Mistake m);

/// The mistakes that apply to `problem` (answer_with_mistake is not nullopt), enumeration order.
std::vector<Mistake> applicable_mistakes(const TransformProblem& problem);

/// Checks `answer` against `reference` (the numbers of solve(problem)) with |got − expected| <=
/// tolerance per entry, and diagnoses mistakes when a given entry is wrong.
CheckResult check_answer(const TransformProblem& problem, const NumericAnswer& reference,
                         const StudentAnswer& answer, double tolerance);

// ---- Credit ------------------------------------------------------------------------------------

enum class CreditPolicy { kPerEntry, kAllOrNothing, kPerMistake };

/// The policy and, for per_mistake, deductions by code (mistake_code / part_code). A mistake code
/// without one costs kDefaultMistakeDeduction; a part without one costs its share of N (12/N for
/// the matrix, 3/N for the point).
struct CreditRules {
    CreditPolicy policy = CreditPolicy::kPerEntry;
    std::map<std::string, double, std::less<>> deductions;
};
inline constexpr double kDefaultMistakeDeduction = 0.5;

/// Why credit was lost.
enum class LossKind {
    kMistake,           ///< per_mistake: a diagnosed mistake's deduction
    kPart,              ///< a missing or mis-shaped part
    kEntriesWrong,      ///< per_entry: wrong entries; per_mistake: entries nothing explains
    kEntriesCancelled,  ///< per_entry: right only because diagnosed mistakes cancel
    kFixedRowWrong,     ///< the fixed row is wrong: 0 points, named so the verdict is explained
    kNotCorrect,        ///< all_or_nothing
};

struct Loss {
    LossKind kind;
    std::optional<Mistake> mistake;  ///< kMistake
    std::optional<Part> part;        ///< kPart
    double points = 0.0;             ///< share of the score, 0..1
    double deduction = 0.0;          ///< per_mistake: the deduction asked (points may be capped)
    std::vector<int> entries;        ///< entry indices concerned (as EntryCheck::index)
};

struct Credit {
    CreditPolicy policy = CreditPolicy::kPerEntry;
    double score = 0.0;     ///< 0..1; 1 exactly when correct
    int entries_total = 0;  ///< N
    int entries_right = 0;  ///< of the N, those earning per_entry credit
    std::vector<Mistake> charged;  ///< the explanation the credit is computed from
    std::vector<Loss> lost;        ///< points add up to 1 − score
};

/// The credit of a checked answer under `rules` (see the file comment). When several smallest
/// explanations exist, the one most favourable to the student is charged.
Credit grade(const TransformProblem& problem, const NumericAnswer& reference,
             const StudentAnswer& answer, const CheckResult& check, double tolerance,
             const CreditRules& rules);

}  // namespace shadelab::core
