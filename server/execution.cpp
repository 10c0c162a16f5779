#include "server/execution.h"

#include <chrono>
#include <new>

namespace shadelab::server {

namespace {

api::Problem make_problem(int status, std::string title, std::string detail) {
    api::Problem p;
    p.status = status;
    p.title = std::move(title);
    p.detail = std::move(detail);
    return p;
}

}  // namespace

api::Problem deadline_problem() {
    return make_problem(504, "Deadline exceeded",
                        "the work did not finish within the job deadline; it was stopped");
}

api::Problem overload_problem(bool draining) {
    return draining ? make_problem(503, "Service unavailable",
                                   "the server is shutting down and accepts no new work")
                    : make_problem(503, "Service unavailable",
                                   "the work queue is full; retry after the Retry-After delay");
}

std::string image_etag(api::Kind kind, const nlohmann::json& body, const api::PngOptions& png) {
    std::string tag = api::etag_for(kind, body);
    if (png.compression_level != api::PngOptions{}.compression_level) {
        tag.insert(tag.size() - 1, "-z" + std::to_string(png.compression_level));
    }
    return tag;
}

WorkOutcome execute(const api::Task& task, WorkItem& item, const api::PngOptions& png,
                    const std::string& etag) {
    return execute_with(item, png, etag, task.pixels(),
                        [&task](core::RunControl& control) { return task.run(control); });
}

WorkOutcome execute_with(
    WorkItem& item, const api::PngOptions& png, const std::string& etag, std::int64_t pixels,
    const std::function<std::expected<api::Output, api::Problem>(core::RunControl&)>& run) {
    if (item.timed_out()) return std::unexpected(deadline_problem());
    if (item.control().canceled()) return std::unexpected(api::canceled_problem());
    const auto start = std::chrono::steady_clock::now();
    try {
        auto output = run(item.control());
        // A run stopped by the watchdog returns canceled_problem(); it was the deadline.
        if (item.timed_out()) return std::unexpected(deadline_problem());
        if (!output) return std::unexpected(std::move(output.error()));
        auto result = std::make_shared<WorkResult>();
        result->pixels = pixels;
        if (auto* image = std::get_if<api::ImageOutput>(&*output)) {
            // Level 1's bands on the compute pool, like the render itself.
            const auto bytes = api::encode_png(image->image, png, item.control().executor());
            result->is_image = true;
            result->body.assign(bytes.begin(), bytes.end());
            result->width = image->image.width;
            result->height = image->image.height;
            result->stats = image->stats.is_object() ? image->stats : nlohmann::json::object();
            if (!result->stats.contains("time_ms")) {
                const std::chrono::duration<double, std::milli> spent =
                    std::chrono::steady_clock::now() - start;
                result->stats["time_ms"] = spent.count();
            }
            result->etag = etag;
        } else {
            result->body = api::output_text(*output);
        }
        return result;
    } catch (const std::bad_alloc&) {
        return std::unexpected(make_problem(503, "Service unavailable",
                                            "not enough memory for this request now"));
    } catch (const std::exception& e) {
        return std::unexpected(make_problem(500, "Internal error", e.what()));
    } catch (...) {
        return std::unexpected(make_problem(500, "Internal error", "unexpected failure"));
    }
}

}  // namespace shadelab::server
