#include "api/compare/compare_request.h"

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "api/compare/compare_mistakes.h"
#include "api/json_reader.h"
#include "api/png_codec.h"

namespace shadelab::api {

namespace {

constexpr const char* kCandidatePointer = "/candidate_png_base64";
constexpr const char* kRequestPointer = "/request";

/// The inner request's problem, its pointers moved under /request (the client sent the inner
/// request inside ours, so "/width" is "/request/width" to them).
Problem under_request(Problem p) {
    for (auto& e : p.errors) e.pointer = std::string(kRequestPointer) + e.pointer;
    if (p.detail.starts_with("/")) p.detail = std::string(kRequestPointer) + p.detail;
    else if (p.detail.starts_with("request:")) p.detail = kRequestPointer + p.detail.substr(7);
    return p;
}

/// Adds a 413/422 problem's field errors to `errors` (limits stay limits). A problem without
/// field errors is added at `fallback_pointer` with its detail.
void absorb(Errors& errors, const Problem& p, const std::string& fallback_pointer) {
    auto add = [&](const std::string& pointer, const std::string& message) {
        if (p.status == 413) errors.add_limit(pointer, message);
        else errors.add(pointer, message);
    };
    if (p.errors.empty()) add(fallback_pointer, p.detail);
    for (const auto& e : p.errors) add(e.pointer, e.message);
}

/// An integral JSON number, or nullopt.
std::optional<long long> integral(const json& object, const char* key) {
    auto it = object.find(key);
    if (it == object.end() || !it->is_number()) return std::nullopt;
    const double d = it->get<double>();
    if (d != static_cast<double>(static_cast<long long>(d))) return std::nullopt;
    return static_cast<long long>(d);
}

/// The canvas size a (valid) render or fill request fixes: a fill's uploaded `image` decides
/// it (the v1 API: its `width`/`height`, if given, must match), else the request's `width` and
/// `height`. nullopt when the request leaves it to defaults; the run then checks it.
std::optional<std::pair<long long, long long>> canvas_size(const json& request,
                                                           const Limits& limits) {
    if (!request.is_object()) return std::nullopt;
    if (auto it = request.find("image"); it != request.end() && it->is_string()) {
        // The header only (the fill's own prepare checked it, and decodes nothing either).
        if (auto size = check_png_base64(it->get_ref<const std::string&>(), limits, "/image"))
            return std::pair<long long, long long>{size->width, size->height};
        return std::nullopt;
    }
    auto w = integral(request, "width"), h = integral(request, "height");
    if (w && h) return std::pair{*w, *h};
    return std::nullopt;
}

/// A 422 at the candidate, with the pointer in the detail as Errors::problem() writes it.
Problem candidate_problem(const std::string& message) {
    Errors errors;
    errors.add(kCandidatePointer, message);
    return errors.problem();
}

Problem size_mismatch(int cw, int ch, long long rw, long long rh) {
    return candidate_problem("is a " + std::to_string(cw) + "x" + std::to_string(ch) +
                             " image but the reference is " + std::to_string(rw) + "x" +
                             std::to_string(rh));
}

class CompareTask final : public Task {
public:
    /// `candidate` is the checked base64 text (check_png_base64) of a PNG of `size`; it is
    /// decoded when the task runs, not when it is prepared.
    CompareTask(std::unique_ptr<Task> reference, std::string candidate, PngSize size,
                core::CompareOptions options, const Limits& limits,
                std::vector<CompareMistake> mistakes, Lang lang, bool listed, DiffPng diff)
        : reference_(std::move(reference)),
          candidate_(std::move(candidate)),
          size_(size),
          options_(options),
          limits_(limits),
          mistakes_(std::move(mistakes)),
          lang_(lang),
          listed_(listed),
          diff_(diff) {}

    std::expected<Output, Problem> run(core::RunControl& control) const override {
        // Render the reference: the same task POST /v1/render or /v1/fill would run, sharing
        // our RunControl so that a cancel stops it and its progress shows.
        auto reference = reference_->run(control);
        if (!reference) return std::unexpected(reference.error());
        if (control.canceled()) return std::unexpected(canceled_problem());
        const auto* image = std::get_if<ImageOutput>(&*reference);
        if (!image) {
            Problem p;
            p.status = 500;
            p.title = "Internal Server Error";
            p.detail = "the reference request did not produce an image";
            return std::unexpected(p);
        }

        return run_on_reference(image->image, control);
    }

    [[nodiscard]] const Task* reference_task() const override { return reference_.get(); }

    std::expected<Output, Problem> run_on_reference(const core::Image8& reference,
                                                    core::RunControl& control) const override {
        // The candidate's pixels: decoded here, on the worker (its header was checked when
        // the request was prepared; a corrupt or truncated stream is a 422 now).
        auto candidate = decode_png_base64(candidate_, limits_, kCandidatePointer);
        if (!candidate) {
            Errors errors;
            absorb(errors, candidate.error(), kCandidatePointer);
            return std::unexpected(errors.problem());
        }
        if (control.canceled()) return std::unexpected(canceled_problem());
        // Compare. The sizes were checked at prepare time where the request fixed them; a
        // canvas left to defaults is checked here.
        auto result = core::compare_images(reference, *candidate, options_, &control);
        if (!result) {
            if (result.error().code == core::ErrorCode::kCanceled)
                return std::unexpected(canceled_problem());
            return std::unexpected(size_mismatch(candidate->width, candidate->height,
                                                 reference.width, reference.height));
        }
        const bool with_diff =
            diff_ == DiffPng::kAlways || (diff_ == DiffPng::kIfFailed && !result->pass);
        json out = compare_result_json(*result, options_, with_diff);
        if (listed_) {
            auto mistake = diagnose(*result, *candidate, control);
            if (!mistake) return std::unexpected(mistake.error());
            out["mistake"] = std::move(*mistake);
        }
        control.set_progress(1.0);
        return out;
    }

    [[nodiscard]] std::int64_t pixels() const override {
        const std::int64_t p = reference_->pixels();
        return p > 0 ? p : candidate_pixels();
    }

    /// The reference run and every listed mistake's (all held from prepare on), the diff
    /// image and its PNG (12 bytes a pixel), the candidate's text and, while it is decoded, its
    /// raw rows and RGB pixels (at most 4 + 3 bytes a pixel).
    [[nodiscard]] std::uint64_t memory_bytes() const override {
        std::uint64_t references = reference_->memory_bytes();
        for (const auto& m : mistakes_) references += m.reference->memory_bytes();
        return references + static_cast<std::uint64_t>(pixels()) * 12 + candidate_.size() +
               static_cast<std::uint64_t>(candidate_pixels()) * 8;
    }

private:
    [[nodiscard]] std::int64_t candidate_pixels() const {
        return std::int64_t(size_.width) * std::int64_t(size_.height);
    }

    /// The first listed mistake whose reference the failed candidate passes, or null (also when
    /// the candidate passed).
    std::expected<json, Problem> diagnose(const core::CompareResult& asked,
                                          const core::Image8& candidate,
                                          core::RunControl& control) const {
        if (asked.pass) return json(nullptr);
        for (const auto& m : mistakes_) {
            auto reference = m.reference->run(control);
            if (!reference) return std::unexpected(reference.error());
            if (control.canceled()) return std::unexpected(canceled_problem());
            const auto* image = std::get_if<ImageOutput>(&*reference);
            if (!image) continue;
            // A patch that changes the canvas cannot be what the candidate shows.
            auto matched = core::compare_images(image->image, candidate, options_, &control);
            if (!matched) {
                if (matched.error().code == core::ErrorCode::kCanceled)
                    return std::unexpected(canceled_problem());
                continue;
            }
            if (matched->pass) return mistake_json(lang_, m, asked, *matched, options_);
        }
        return json(nullptr);
    }

    std::unique_ptr<Task> reference_;
    std::string candidate_;
    PngSize size_;
    core::CompareOptions options_;
    Limits limits_;
    std::vector<CompareMistake> mistakes_;
    Lang lang_;
    bool listed_;  ///< the body listed `mistakes`: the answer has "mistake"
    DiffPng diff_;
};

}  // namespace

nlohmann::json compare_result_json(const core::CompareResult& r,
                                   const core::CompareOptions& options, bool with_diff) {
    json out = {
        {"pass", r.pass},
        {"max_error", r.max_error},
        {"mean_error", r.mean_error},
        {"rmse", r.rmse},
        {"psnr", r.psnr ? json(*r.psnr) : json(nullptr)},
        {"pixels_failed", r.pixels_failed},
        {"percent_failed", r.percent_failed},
        {"pixels_forgiven", r.pixels_forgiven},
        {"hard_failed", r.hard_failed},
        {"max_error_pixel", r.max_x >= 0 ? json::array({r.max_x, r.max_y}) : json(nullptr)},
        {"width", r.width},
        {"height", r.height},
        {"threshold", options.threshold},
        {"fail_percent", options.fail_percent},
        {"hard_fail", options.hard_fail},
        {"aliasing_tolerance", options.aliasing_tolerance},
    };
    out["diff_png_base64"] = with_diff ? json(base64_encode(encode_png(r.diff))) : json(nullptr);
    return out;
}

Prepared prepare_compare(const nlohmann::json& body, const Limits& limits) {
    Errors errors;
    ObjectReader r(body, "", errors);
    if (!r.valid()) return std::unexpected(errors.problem());

    // Top-level fields.
    const auto kind_name = r.one_of("kind", {"render", "fill"});
    const json* request = r.require("request");
    const json* candidate_text = r.require("candidate_png_base64");
    core::CompareOptions options;
    if (auto v = r.number("threshold", 0.0, 1.0, 0.02)) options.threshold = *v;
    if (auto v = r.number("fail_percent", 0.0, 100.0, 0.5)) options.fail_percent = *v;
    if (auto v = r.number("hard_fail", 0.0, 1.0, 0.5)) options.hard_fail = *v;
    if (auto v = r.boolean("aliasing_tolerance", false)) options.aliasing_tolerance = *v;
    const auto lang = r.one_of("lang", {"en", "ru"}, "en");
    const auto diff = r.one_of("diff_png", {"always", "if_failed", "never"}, "always");
    const json* mistakes_field = r.find("mistakes");
    r.finish();

    // The reference request, validated as its own endpoint would validate it.
    std::unique_ptr<Task> reference;
    if (kind_name && request) {
        const Kind kind = *parse_kind(*kind_name);
        auto prepared = prepare(kind, *request, limits);
        if (prepared) {
            reference = std::move(*prepared);
        } else {
            Problem p = under_request(prepared.error());
            // Anything but a field error (a 501 of a kind not built in) is passed on as it is.
            if (p.status != 413 && p.status != 422) return std::unexpected(p);
            if (errors.empty()) return std::unexpected(p);
            absorb(errors, p, kRequestPointer);
        }
    }

    // The listed mistakes, once the request is known to be valid.
    std::vector<CompareMistake> mistakes;
    if (reference && mistakes_field)
        mistakes = read_mistakes(mistakes_field, *parse_kind(*kind_name), *request, limits, errors);

    // The candidate: its base64 and PNG header against the limits; its pixels are decoded
    // by the task, on a worker (check_png_base64).
    std::optional<PngSize> candidate;
    if (candidate_text) {
        if (!candidate_text->is_string()) {
            errors.add(kCandidatePointer,
                       "must be a string (a PNG as base64), got " + type_phrase(*candidate_text));
        } else {
            auto size = check_png_base64(candidate_text->get_ref<const std::string&>(), limits,
                                         kCandidatePointer);
            if (size) candidate = *size;
            else absorb(errors, size.error(), kCandidatePointer);
        }
    }
    if (!errors.empty()) return std::unexpected(errors.problem());

    // A candidate of another size than the reference is a 422 now, not a failed job later,
    // whenever the request fixes the canvas (see canvas_size), or its pixel count tells.
    if (auto size = canvas_size(*request, limits)) {
        if (size->first != candidate->width || size->second != candidate->height)
            return std::unexpected(
                size_mismatch(candidate->width, candidate->height, size->first, size->second));
    }
    if (const std::int64_t p = reference->pixels();
        p > 0 && p != std::int64_t(candidate->width) * std::int64_t(candidate->height)) {
        return std::unexpected(candidate_problem(
            "is a " + std::to_string(candidate->width) + "x" + std::to_string(candidate->height) +
            " image but the reference has " + std::to_string(p) + " pixels"));
    }

    return std::make_unique<CompareTask>(
        std::move(reference), candidate_text->get_ref<const std::string&>(), *candidate, options,
        limits, std::move(mistakes), lang && *lang == "ru" ? Lang::kRu : Lang::kEn,
        mistakes_field != nullptr,
        !diff || *diff == "always"  ? DiffPng::kAlways
        : *diff == "if_failed" ? DiffPng::kIfFailed
                               : DiffPng::kNever);
}

}  // namespace shadelab::api
