// Placeholder until the transform issue lands: answers 501 so nothing pretends to work.
#include "api/transform/problems.h"

namespace shadelab::api {
std::expected<nlohmann::json, Problem> rotation_problems(const std::map<std::string, std::string>&,
                                                         const Limits&) {
    Problem p;
    p.status = 501;
    p.detail = "not implemented yet";
    return std::unexpected(p);
}
}  // namespace shadelab::api
