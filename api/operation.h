#pragma once
/// \file
/// The operations the service offers (render, fill, transform, check, compare), behind one
/// interface so that the HTTP routes, the job queue and the offline CLI run them the same way:
/// `prepare` validates a parsed body (cheap, on the I/O thread, before anything is queued) and
/// returns a Task; `Task::run` does the work (on a worker) and can be canceled cooperatively.

#include <cstdint>
#include <expected>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "api/limits.h"
#include "api/problem.h"
#include "core/common/run_control.h"
#include "core/image/image.h"

namespace shadelab::api {

enum class Kind { kRender, kFill, kTransform, kCheck, kCompare };

/// "render" -> Kind::kRender, ...; nullopt for anything else.
std::optional<Kind> parse_kind(std::string_view name);
std::string_view kind_name(Kind kind);
/// True for the kinds whose result is an image (render, fill).
bool is_image_kind(Kind kind);

/// An image result; the server encodes it as PNG or as the JSON envelope
/// `{"png_base64","width","height","stats"}` depending on `Accept`.
struct ImageOutput {
    core::Image8 image;
    nlohmann::json stats = nlohmann::json::object();  ///< counts: pixels filled, spans, faces ...
};

/// A JSON document already written as compact text (JsonWriter): the same bytes dump() would
/// give, without building the tree first.
struct JsonText {
    std::string text;
};

/// What a run produced: an image or a JSON document (as a tree or as text).
using Output = std::variant<ImageOutput, nlohmann::json, JsonText>;

/// A JSON output as a tree (JsonText parsed); for callers that inspect the document.
nlohmann::json output_json(const Output& output);
/// A JSON output as compact text, the bytes the server sends.
std::string output_text(const Output& output);

/// A validated request, ready to run. Immutable once prepared; run() may be called from any
/// thread, and more than once (each run gives the same result).
class Task {
public:
    virtual ~Task() = default;
    /// Does the work. Polls `control.canceled()` and reports `control.set_progress()` where the
    /// work is long; returns `canceled_problem()` when canceled.
    [[nodiscard]] virtual std::expected<Output, Problem> run(core::RunControl& control) const = 0;
    /// Pixels of the output canvas (0 for JSON results), for metrics.
    [[nodiscard]] virtual std::int64_t pixels() const { return 0; }
    /// A task whose run renders a reference image first (compare): that step as a Task of its
    /// own, so that a cached reference can stand in for it; nullptr for the others.
    [[nodiscard]] virtual const Task* reference_task() const { return nullptr; }
    /// The rest of run() given the reference's image (the output of reference_task(), PNG-
    /// decoded or not: the same pixels give the same result). A 500 problem for tasks without
    /// a reference step.
    [[nodiscard]] virtual std::expected<Output, Problem> run_on_reference(
        const core::Image8& reference, core::RunControl& control) const;
    /// Bytes a run holds at most, estimated before it runs (the server admits work by it):
    /// working buffers and the output. By default 64 KiB and 16 bytes per canvas pixel (an
    /// RGBA8 canvas, a fill's order or stack, the PNG); tasks that make more (meshes) say so.
    [[nodiscard]] virtual std::uint64_t memory_bytes() const {
        return (std::uint64_t{64} << 10) + static_cast<std::uint64_t>(pixels()) * 16;
    }
};

using Prepared = std::expected<std::unique_ptr<Task>, Problem>;

/// Validates `body` (already parsed by parse_json_strict) as a request of `kind`.
/// Errors: 413 (over `limits`) or 422 (invalid), naming fields by JSON pointer.
Prepared prepare(Kind kind, const nlohmann::json& body, const Limits& limits);

/// The problem a canceled run returns (409).
Problem canceled_problem();

/// The service and renderer version ("0.1.0"), part of every ETag.
std::string_view renderer_version();

/// Strong ETag (quoted) of a request: a 128-bit hash of the kind, the canonical text of the parsed
/// body (object keys sorted, no white space, so key order and spacing do not change it), the
/// renderer version and, for image kinds, the PNG encoder's version (png_encoder_version()).
std::string etag_for(Kind kind, const nlohmann::json& body);

}  // namespace shadelab::api
