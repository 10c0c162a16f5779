// libFuzzer target for the request path every HTTP body takes: bytes -> parse_json_strict ->
// api::prepare(kind) -> Task::run, for every kind. The first input byte picks the kind; the rest
// is the body. Limits are small so that a valid request runs in milliseconds; any crash,
// sanitizer report, uncaught exception or 5xx problem is a finding.
//
// First bytes 5 and 6 are GET /v1/render.png and /v1/fill.png: the rest is the `scene` text
// (base64url of deflate), decoded by api::decode_scene before the same path; 7 and 8 the same
// routes with the rest taken as the compressed stream itself (base64url-encoded here), so the
// fuzzer reaches inflate without having to find valid base64 first.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "api/json_parse.h"
#include "api/operation.h"
#include "api/scene_url.h"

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

/// base64url without padding, written out here (the decoder under test is the other side).
std::string base64url(std::string_view bytes) {
    static constexpr char kA[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
    std::string out;
    unsigned acc = 0;
    int bits = 0;
    for (const char ch : bytes) {
        acc = ((acc << 8) | static_cast<unsigned char>(ch)) & 0xffffu;
        bits += 8;
        while (bits >= 6) {
            bits -= 6;
            out += kA[(acc >> bits) & 63];
        }
    }
    if (bits > 0) out += kA[(acc << (6 - bits)) & 63];
    return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const unsigned route = data[0] % 9u;
    const shadelab::api::Kind kind = route < 5 ? kKinds[route]
                                     : route % 2 == 1 ? shadelab::api::Kind::kRender
                                                      : shadelab::api::Kind::kFill;
    std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    static const shadelab::api::Limits limits = small_limits();

    std::string scene_text;
    if (route >= 5) {
        std::string encoded(text);
        if (route >= 7) encoded = base64url(text);
        auto decoded = shadelab::api::decode_scene(encoded, 64 << 10);
        if (!decoded) {
            const int status = decoded.error().status;
            if (status != 413 && status != 422) std::abort();  // bad scenes are 413 or 422
            if (decoded.error().errors.empty() || decoded.error().errors[0].pointer != "/scene")
                std::abort();
            return 0;
        }
        scene_text = std::move(*decoded);
        text = scene_text;
    }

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
