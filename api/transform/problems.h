#pragma once
/// \file
/// GET /v1/problems/rotation: the lecture's rotation problem sets (`variant=1|2`) or a
/// deterministic random set (`seed=N`, with `count=K`, `kinds=...` and `angles=...` filters).

#include <expected>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/limits.h"
#include "api/problem.h"
#include "core/transform/solution.h"

namespace shadelab::api {

/// What a random set is drawn from. `kinds` are among "x", "y", "z" (about that axis through the
/// origin), "point" (about an axis parallel to x, y or z through a point), "arbitrary" (about an
/// arbitrary axis through the origin). With `counts` (one per kind, each >= 1) the set is
/// counts[k] problems of kinds[k], in the order listed; without, `count` problems whose kinds are
/// drawn uniformly. `angles` in degrees, drawn uniformly (an angle listed twice, twice as often).
struct RandomFilters {
    std::vector<std::string> kinds;
    std::vector<int> counts;
    std::vector<int> angles;
    int count = 10;
};

/// The angles a random set may use: the multiples of 15° in 15..345 other than 180.
std::vector<int> allowed_angles();

/// True when `problem` would hide a diagnosable mistake, so the generator never emits it: its point
/// does not move (it lies on the axis), some applicable mistake leaves the matrix unchanged, or
/// two different sets of up to three
/// applicable mistakes (the empty set, the right answer, included) give the same matrix and
/// point, each entry within 0.01.
bool hides_a_mistake(const core::TransformProblem& problem);

/// `query` holds the decoded query parameters (name -> value). Answers
/// `{"variant", "problems"}` or `{"seed", "count", "kinds", "angles", "problems"}` with problems
/// `{"id","kind","text_ru","text_en","request"}`, or a 422 naming the bad parameter (pointer
/// "/variant", "/seed", "/count", "/kinds", "/angles").
std::expected<nlohmann::json, Problem> rotation_problems(
    const std::map<std::string, std::string>& query, const Limits& limits);

}  // namespace shadelab::api
