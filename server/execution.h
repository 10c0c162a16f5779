#pragma once
/// \file
/// Running a prepared Task on a worker and turning its output into bytes: PNG for images (with
/// their strong ETag), JSON text for documents. The same function serves the synchronous routes
/// and the jobs, so a job's result is byte for byte the synchronous answer.

#include <cstdint>
#include <expected>
#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "api/operation.h"
#include "api/png_codec.h"
#include "api/problem.h"
#include "server/work_queue.h"

namespace shadelab::server {

/// A finished run, immutable and shared between a job and the responses that send it.
struct WorkResult {
    bool is_image = false;
    std::string body;   ///< PNG bytes (images) or JSON text (documents)
    int width = 0;      ///< images only
    int height = 0;     ///< images only
    nlohmann::json stats = nlohmann::json::object();  ///< images only
    std::string etag;   ///< quoted strong ETag of the PNG (images only)
    std::int64_t pixels = 0;  ///< canvas pixels, for metrics

    /// Bytes kept in memory for this result (the job store's cap counts these).
    [[nodiscard]] std::size_t bytes() const noexcept { return body.size() + 512; }
};

using WorkOutcome = std::expected<std::shared_ptr<const WorkResult>, api::Problem>;

/// Runs `task` under `item`'s control and encodes the output. Never throws: a canceled run is
/// 409, a deadline 504, an exhausted memory 503, anything unexpected 500.
WorkOutcome execute(const api::Task& task, WorkItem& item, const api::PngOptions& png,
                    const std::string& etag);

/// execute() with the run given as a function of the control (the compare step on a cached
/// reference); `pixels` is the task's canvas, for metrics.
WorkOutcome execute_with(
    WorkItem& item, const api::PngOptions& png, const std::string& etag, std::int64_t pixels,
    const std::function<std::expected<api::Output, api::Problem>(core::RunControl&)>& run);

/// The ETag of an image result: api::etag_for, with the PNG compression level folded in when it
/// is not the default (other bytes must not share a strong tag).
std::string image_etag(api::Kind kind, const nlohmann::json& body, const api::PngOptions& png);

/// 504: the work ran past its deadline.
api::Problem deadline_problem();
/// 503: the queue is full or the server is draining (the caller adds Retry-After).
api::Problem overload_problem(bool draining);

}  // namespace shadelab::server
