#include "server/exchange.h"

#include <charconv>
#include <map>

#include "api/image_envelope.h"
#include "api/json_parse.h"
#include "server/responses.h"

namespace shadelab::server {

namespace {

api::Problem query_problem(const std::string& name, std::string message) {
    return api::invalid_field("/" + api::pointer_token(name), std::move(message));
}

}  // namespace

std::optional<nlohmann::json> Exchange::read_body() {
    const auto ct = req_.find(http::field::content_type);
    if (ct == req_.end() || !is_json_content_type(ct->value())) {
        answer(problem_response(
            415, ct == req_.end() ? "a request body needs Content-Type: application/json"
                                  : "the body must be application/json"));
        return std::nullopt;
    }
    auto body = api::parse_json_strict(req_.body());
    if (!body) {
        answer(problem_response(body.error()));
        return std::nullopt;
    }
    return std::move(*body);
}

bool Exchange::read_query(std::string_view query, bool image, api::PngOptions& png,
                          std::optional<std::string>* scene) {
    std::map<std::string, std::string> params;
    std::string bad;
    if (!parse_query(query, params, bad)) {
        answer(problem_response(api::bad_request(bad)));
        return false;
    }
    for (const auto& [name, value] : params) {
        if (name == "png_compression" && image) {
            int level = -1;
            const auto [end, ec] =
                std::from_chars(value.data(), value.data() + value.size(), level);
            if (ec != std::errc{} || end != value.data() + value.size() || level < 0 ||
                level > 9) {
                answer(problem_response(
                    query_problem(name, "png_compression must be an integer 0..9")));
                return false;
            }
            png.compression_level = level;
        } else if (name == "scene" && scene != nullptr) {
            *scene = value;
        } else {
            answer(problem_response(query_problem(name, "unknown query parameter")));
            return false;
        }
    }
    return true;
}

std::optional<ImageFormat> Exchange::image_format() {
    const auto accept = req_.find(http::field::accept);
    const ImageFormat f =
        negotiate_image(accept == req_.end() ? std::string_view{} : accept->value());
    if (f == ImageFormat::kNone) {
        answer(problem_response(406, "images are served as image/png or application/json"));
        return std::nullopt;
    }
    return f;
}

std::shared_ptr<const api::Task> admit(Exchange& ex, std::unique_ptr<api::Task> task) {
    MemoryBudget& budget = ex.app().budget;
    const std::uint64_t bytes = task->memory_bytes() + ex.request().body().size();
    auto reservation = Reservation::try_take(budget, bytes);
    if (!reservation) {
        constexpr std::uint64_t kMiB = 1u << 20;
        if (bytes > budget.capacity()) {
            ex.answer(problem_response(
                413, "this request needs about " + std::to_string(bytes / kMiB + 1) +
                         " MiB, more than the memory budget of " +
                         std::to_string(budget.capacity() / kMiB) + " MiB"));
        } else {
            ex.answer(with_retry_after(
                problem_response(503, "the memory budget is taken by admitted work (" +
                                          std::to_string(budget.used() / kMiB) + " of " +
                                          std::to_string(budget.capacity() / kMiB) +
                                          " MiB); retry after the Retry-After delay"),
                kRetryAfterBusy));
        }
        return nullptr;
    }
    struct Held {
        std::unique_ptr<api::Task> task;
        std::shared_ptr<Reservation> reservation;
    };
    auto held = std::make_shared<Held>(Held{std::move(task), std::move(reservation)});
    const api::Task* raw = held->task.get();
    return std::shared_ptr<const api::Task>(std::move(held), raw);
}

Response with_retry_after(Response res, std::string_view seconds) {
    res.set(http::field::retry_after, seconds);
    return res;
}

Response overload_response(bool draining) {
    return with_retry_after(problem_response(overload_problem(draining)),
                            draining ? kRetryAfterDraining : kRetryAfterBusy);
}

Response result_response(const WorkResult& result, ImageFormat format) {
    Response res{http::status::ok, 11};
    if (!result.is_image) {
        res.set(http::field::content_type, "application/json");
        res.body() = result.body;
        return res;
    }
    res.set(http::field::vary, "Accept");
    res.set(http::field::cache_control, "no-cache");
    res.set(http::field::etag, representation_etag(result, format));
    if (format == ImageFormat::kJson) {
        const std::span<const std::uint8_t> bytes(
            reinterpret_cast<const std::uint8_t*>(result.body.data()), result.body.size());
        res.set(http::field::content_type, "application/json");
        res.body() = api::image_envelope(bytes, result.width, result.height, result.stats);
    } else {
        res.set(http::field::content_type, "image/png");
        res.body() = result.body;
    }
    return res;
}

std::string representation_etag(const WorkResult& result, ImageFormat format) {
    return format == ImageFormat::kJson ? api::image_envelope_etag(result.etag) : result.etag;
}

}  // namespace shadelab::server
