#pragma once
/// \file
/// The texts of POST /v1/check, in English and Russian: each diagnosis' message, written for the
/// actual problem (its angle, axis, centre, point, the entries a mistake changes and their right
/// values), and the reason of each lost amount of credit. Clients show these texts as they are.

#include <string>
#include <string_view>
#include <vector>

#include "core/transform/check.h"
#include "core/transform/solution.h"

namespace shadelab::api {

enum class Lang { kEn, kRu };

/// The language of `Accept-Language` (RFC 9110 §12.5.4): the supported one (ru or en, a tag such
/// as ru-RU counting as ru) of highest q-value, the first listed on ties; nullopt when neither is
/// acceptable or the header is empty. `*` counts as en.
std::optional<Lang> language_from_accept(std::string_view header);

/// What the student gave that is not in shape, for the texts: "3 rows of 3 entries", "4".
struct ShapeNotes {
    std::string matrix;  ///< e.g. "3 rows of 3 entries" (en) — empty when in shape
    std::string matrix_ru;
    std::size_t point_size = 0;  ///< entries of a mis-shaped point
};

/// Everything the texts are built from.
struct CheckContext {
    const core::TransformProblem& problem;
    const core::Solution& solution;
    const core::CheckResult& check;
    double tolerance;
    ShapeNotes shape;
};

/// The message of one diagnosed mistake.
std::string mistake_message(Lang lang, const CheckContext& ctx, core::Mistake m);
/// The message of a missing or mis-shaped part.
std::string part_message(Lang lang, const CheckContext& ctx, core::Part p);
/// The reason of one lost amount.
std::string loss_message(Lang lang, const CheckContext& ctx, const core::Credit& credit,
                         const core::Loss& loss);
/// The code of a loss: the mistake's or part's code, or "entries_wrong", "entries_cancelled",
/// "fixed_row_wrong", "not_correct".
std::string_view loss_code(const core::Loss& loss);
/// "/answer/matrix/1/2" or "/answer/point/0" for an entry index.
std::string entry_pointer(int index);
/// The right value of an entry: its exact form (SymPy syntax) when there is one, else the number.
std::string right_value_text(const core::Solution& s, int index);

}  // namespace shadelab::api
