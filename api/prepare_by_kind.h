#pragma once
/// \file
/// The per-kind `prepare` functions behind api::prepare (operation.cpp). Each lives beside its
/// request mapping: api/fill/, api/render/, api/transform/, api/compare/.

#include "api/operation.h"

namespace shadelab::api {

Prepared prepare_fill(const nlohmann::json& body, const Limits& limits);
Prepared prepare_render(const nlohmann::json& body, const Limits& limits);
Prepared prepare_transform(const nlohmann::json& body, const Limits& limits);
Prepared prepare_check(const nlohmann::json& body, const Limits& limits);
Prepared prepare_compare(const nlohmann::json& body, const Limits& limits);

}  // namespace shadelab::api
