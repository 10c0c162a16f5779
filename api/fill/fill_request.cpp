// Placeholder until the fill issue lands: answers 501 so nothing pretends to work.
#include "api/kinds.h"

namespace shadelab::api {
Prepared prepare_fill(const nlohmann::json&, const Limits&) {
    Problem p;
    p.status = 501;
    p.detail = "not implemented yet";
    return std::unexpected(p);
}
}  // namespace shadelab::api
