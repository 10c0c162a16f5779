#pragma once
/// \file
/// The listed mistakes of POST /v1/compare: `"mistakes": [{"code", "request_patch", "message"}]`.
/// When the candidate fails, it is compared with the reference of each patched request (RFC 7386
/// merge patch of `request`) in turn, with the same options; the first it passes names the
/// mistake. Its message is the one the body gives, else a default one written here for the code
/// and the actual figures (which parameters differ and how, the failed pixels, the PSNR against
/// both references), in the language of `lang`.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/json_reader.h"
#include "api/operation.h"
#include "api/transform/check_text.h"
#include "core/compare/image_compare.h"

namespace shadelab::api {

/// At most this many mistakes a compare request lists (each one may render a reference).
inline constexpr std::size_t kMaxCompareMistakes = 10;
/// The longest code and message a mistake may give.
inline constexpr std::size_t kMaxMistakeCode = 64;
inline constexpr std::size_t kMaxMistakeMessage = 4000;

/// One parameter a mistake's patch changes: where, the asked value, the patched one (null when
/// absent).
struct PatchChange {
    std::string pointer;  ///< into the request, e.g. "/shading"
    nlohmann::json asked;
    nlohmann::json instead;
};

/// A listed mistake, validated: its reference run prepared.
struct CompareMistake {
    std::string code;
    std::optional<std::string> message;  ///< the body's own, else the default is written
    std::vector<PatchChange> changes;
    std::unique_ptr<Task> reference;
};

/// Reads `mistakes` (may be null: none) of a compare body whose `kind` and `request` are valid;
/// errors point at /mistakes/i/... (a patched request's own errors under its request_patch).
std::vector<CompareMistake> read_mistakes(const json* mistakes, Kind kind, const json& request,
                                          const Limits& limits, Errors& errors);

/// The parameters `patch` changes in `request` (leaves of the patch whose value differs).
std::vector<PatchChange> patch_changes(const json& request, const json& patch);

/// The default message of a matched mistake: what the patch changes, the explanation of a code
/// this catalogue knows (shading, fill algorithm, connectivity, attenuation), and the figures of
/// the candidate against the asked reference (`asked`) and the mistaken one (`matched`).
std::string default_mistake_message(Lang lang, const CompareMistake& mistake,
                                    const core::CompareResult& asked,
                                    const core::CompareResult& matched,
                                    const core::CompareOptions& options);

/// `"mistake"` of the answer: `{"code", "message", "message_source": "request" | "default",
/// "changes": [{"pointer", "asked", "instead"}], "psnr", "max_error", "pixels_failed",
/// "percent_failed"}` (the figures against the mistaken reference).
json mistake_json(Lang lang, const CompareMistake& mistake, const core::CompareResult& asked,
                  const core::CompareResult& matched, const core::CompareOptions& options);

}  // namespace shadelab::api
