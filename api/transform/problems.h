#pragma once
/// \file
/// GET /v1/problems/rotation: the lecture's rotation problem sets (`variant=1|2`) or a
/// deterministic random set (`seed=N&count=K`).

#include <expected>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "api/limits.h"
#include "api/problem.h"

namespace shadelab::api {

/// `query` holds the decoded query parameters (name -> value). Answers
/// `{"variant" or "seed", "problems": [{"id","text_ru","text_en","request"}]}`, or a 422 naming
/// the bad parameter (pointer "/variant", "/seed", "/count").
std::expected<nlohmann::json, Problem> rotation_problems(
    const std::map<std::string, std::string>& query, const Limits& limits);

}  // namespace shadelab::api
