// libFuzzer target for the request path every HTTP body takes: bytes -> parse_json_strict ->
// api::prepare(kind) -> Task::run, for every kind. The first input byte picks the kind; the rest
// is the body. Limits are small so that a valid request runs in milliseconds; any crash,
// sanitizer report, uncaught exception or 5xx problem is a finding.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "api/json_parse.h"
#include "api/operation.h"

namespace {

constexpr shadelab::api::Kind kKinds[] = {
    shadelab::api::Kind::kRender, shadelab::api::Kind::kFill, shadelab::api::Kind::kTransform,
    shadelab::api::Kind::kCheck, shadelab::api::Kind::kCompare};

shadelab::api::Limits small_limits() {
    shadelab::api::Limits l;
    l.max_dimension = 64;
    l.max_pixels = 64 * 64;
    l.max_vertices = 20'000;
    l.max_faces = 20'000;
    l.max_random_problems = 10;
    return l;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const shadelab::api::Kind kind = kKinds[data[0] % std::size(kKinds)];
    const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    static const shadelab::api::Limits limits = small_limits();

    auto body = shadelab::api::parse_json_strict(text);
    if (!body) {
        if (body.error().status != 400) std::abort();  // malformed JSON is always a 400
        return 0;
    }
    auto task = shadelab::api::prepare(kind, *body, limits);
    if (!task) {
        const int status = task.error().status;
        // Bad input is a 4xx, never a 5xx.
        if (status < 400 || status > 499) std::abort();
        (void)task.error().to_json().dump();
        return 0;
    }
    shadelab::core::RunControl control;
    auto output = (*task)->run(control);
    if (!output && output.error().status >= 500) std::abort();
    return 0;
}
