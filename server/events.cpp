#include "server/events.h"

#include <cstdio>
#include <string>

namespace shadelab::server {

void print_event(const nlohmann::ordered_json& line) {
    const std::string text =
        line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
}

}  // namespace shadelab::server
