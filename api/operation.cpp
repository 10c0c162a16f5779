#include "api/operation.h"

#include <array>
#include <cstdio>

#include "api/png_codec.h"
#include "api/prepare_by_kind.h"

#ifndef SHADELAB_VERSION
#error "SHADELAB_VERSION must be defined by the build"
#endif

namespace shadelab::api {

std::optional<Kind> parse_kind(std::string_view name) {
    if (name == "render") return Kind::kRender;
    if (name == "fill") return Kind::kFill;
    if (name == "transform") return Kind::kTransform;
    if (name == "check") return Kind::kCheck;
    if (name == "compare") return Kind::kCompare;
    return std::nullopt;
}

std::string_view kind_name(Kind kind) {
    switch (kind) {
        case Kind::kRender: return "render";
        case Kind::kFill: return "fill";
        case Kind::kTransform: return "transform";
        case Kind::kCheck: return "check";
        case Kind::kCompare: return "compare";
    }
    return "unknown";
}

bool is_image_kind(Kind kind) { return kind == Kind::kRender || kind == Kind::kFill; }

Prepared prepare(Kind kind, const nlohmann::json& body, const Limits& limits) {
    switch (kind) {
        case Kind::kRender: return prepare_render(body, limits);
        case Kind::kFill: return prepare_fill(body, limits);
        case Kind::kTransform: return prepare_transform(body, limits);
        case Kind::kCheck: return prepare_check(body, limits);
        case Kind::kCompare: return prepare_compare(body, limits);
    }
    return std::unexpected(invalid_field("", "unknown kind"));
}

Problem canceled_problem() {
    Problem p;
    p.status = 409;
    p.title = "Canceled";
    p.detail = "the job was canceled before it finished";
    return p;
}

std::expected<Output, Problem> Task::run_on_reference(const core::Image8& /*reference*/,
                                                      core::RunControl& /*control*/) const {
    Problem p;
    p.status = 500;
    p.title = "Internal Server Error";
    p.detail = "this task has no reference step";
    return std::unexpected(p);
}

std::string_view renderer_version() { return SHADELAB_VERSION; }

std::string etag_for(Kind kind, const nlohmann::json& body) {
    // Two 64-bit FNV-1a hashes with different offset bases: 128 bits, enough that two different
    // requests never share a tag in practice. nlohmann's object is an ordered map, so dump() is
    // canonical (sorted keys, no white space, shortest round-trip numbers).
    std::string text;
    text.reserve(256);
    text += kind_name(kind);
    text += '\n';
    text += renderer_version();
    text += '\n';
    if (is_image_kind(kind)) {  // the same pixels are other bytes when the encoder changes
        text += png_encoder_version();
        text += '\n';
    }
    text += body.dump();
    std::uint64_t h1 = 0xcbf29ce484222325ull, h2 = 0x84222325cbf29ce4ull;
    for (unsigned char c : text) {
        h1 = (h1 ^ c) * 0x100000001b3ull;
        h2 = (h2 ^ c) * 0x100000001b3ull;
        h2 ^= h2 >> 29;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "\"%016llx%016llx\"", static_cast<unsigned long long>(h1),
                  static_cast<unsigned long long>(h2));
    return buf;
}

nlohmann::json output_json(const Output& output) {
    if (const auto* text = std::get_if<JsonText>(&output)) return nlohmann::json::parse(text->text);
    return std::get<nlohmann::json>(output);
}

std::string output_text(const Output& output) {
    if (const auto* text = std::get_if<JsonText>(&output)) return text->text;
    return std::get<nlohmann::json>(output).dump(-1, ' ', false,
                                                 nlohmann::json::error_handler_t::replace);
}

}  // namespace shadelab::api
