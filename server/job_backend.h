#pragma once
/// \file
/// Where asynchronous jobs live, behind one interface so that the job routes do not care: the
/// embedded in-memory store (JobStore, the default: one process, nothing to run beside it), or
/// Redis (RedisJobBackend, `--redis URL`: every replica takes work from one stream, and any
/// replica serves any job's status and result).

#include <chrono>
#include <cstdint>
#include <expected>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "api/operation.h"
#include "api/problem.h"
#include "server/job_store.h"

namespace shadelab::server {

/// What POST /v1/jobs hands to a backend, validated already.
struct JobSubmission {
    api::Kind kind = api::Kind::kRender;
    const nlohmann::json* request = nullptr;    ///< the inner request (a backend may store it)
    std::shared_ptr<const api::Task> task;      ///< prepared from `request` (local backends run it)
    std::string etag;                           ///< of an image result, else empty
    api::PngOptions png;
    std::string idempotency_key;                ///< empty: none
    std::string fingerprint;                    ///< kind + canonical request + PNG level
};

class JobBackend {
public:
    using SubmitStatus = JobStore::SubmitStatus;
    using ChangeStatus = JobStore::ChangeStatus;
    using Submitted = JobStore::Submitted;

    virtual ~JobBackend() = default;

    virtual Submitted submit(JobSubmission submission) = 0;
    /// The job (nullopt: unknown or expired); a 503 problem when the backend is unreachable.
    /// `with_result`: also fetch the result's bytes (status reads skip them).
    virtual std::expected<std::optional<JobView>, api::Problem> get(const std::string& id,
                                                                     bool with_result) = 0;
    virtual ChangeStatus cancel(const std::string& id, std::optional<JobView>& view) = 0;
    virtual ChangeStatus forget(const std::string& id) = 0;
    /// Retention by time and bytes (the server calls it every second).
    virtual void sweep() = 0;
    /// A client received the outcome of finished job `id` (JobStore::mark_fetched).
    virtual void mark_fetched(const std::string& /*id*/) {}
    /// Finished jobs kept in this process whose outcome no client fetched yet: the drain
    /// lingers for them (`--drain-linger`). 0 with Redis: its results outlive the process.
    [[nodiscard]] virtual std::size_t unfetched() const { return 0; }
    /// False while the backend cannot take or serve jobs (Redis lost): /readyz is 503.
    [[nodiscard]] virtual bool ready() const = 0;
    /// Why not ready, for the /readyz problem.
    [[nodiscard]] virtual std::string not_ready_reason() const { return {}; }
    /// Bytes of results this process keeps in its memory (they count against the budget).
    [[nodiscard]] virtual std::uint64_t retained_bytes() { return 0; }
    /// Prometheus gauges and counters of the backend (jobs by state, result bytes, ...).
    [[nodiscard]] virtual std::string metrics_text() = 0;
    /// Starts taking work (Redis: the stream consumer); after the server's queue exists.
    virtual void start() {}
    /// Drain: takes no new work from elsewhere; what runs goes on.
    virtual void stop_taking() {}
    /// Stops the backend's threads (after the workers were joined).
    virtual void stop() {}
};

/// The 503 problem of a lost backend.
api::Problem backend_unavailable_problem(const std::string& why);

/// The embedded default: JobStore and the local work queue, exactly as without an interface.
class LocalJobBackend final : public JobBackend {
public:
    /// `on_fetched`: JobStore's (the drain's wake-up).
    LocalJobBackend(std::chrono::milliseconds ttl, std::uint64_t memory_cap, WorkQueue& queue,
                    std::chrono::milliseconds deadline, std::function<void()> on_fetched = {})
        : store_(ttl, memory_cap, &JobStore::Clock::now, std::move(on_fetched)),
          queue_(queue),
          deadline_(deadline) {}

    Submitted submit(JobSubmission s) override;
    std::expected<std::optional<JobView>, api::Problem> get(const std::string& id,
                                                             bool with_result) override;
    ChangeStatus cancel(const std::string& id, std::optional<JobView>& view) override;
    ChangeStatus forget(const std::string& id) override { return store_.forget(id); }
    void sweep() override { store_.sweep(); }
    void mark_fetched(const std::string& id) override { store_.mark_fetched(id); }
    [[nodiscard]] std::size_t unfetched() const override { return store_.unfetched(); }
    [[nodiscard]] bool ready() const override { return true; }
    [[nodiscard]] std::uint64_t retained_bytes() override { return store_.result_bytes(); }
    [[nodiscard]] std::string metrics_text() override;

    JobStore& store() noexcept { return store_; }

private:
    JobStore store_;
    WorkQueue& queue_;
    const std::chrono::milliseconds deadline_;
};

/// `# HELP`/`# TYPE` and one sample of a gauge, Prometheus text.
std::string gauge_text(std::string_view name, std::string_view help, double value);
/// `# HELP`/`# TYPE` and the samples of a counter, Prometheus text: `name{label="value"} count`
/// for each (value, count) of `samples`, or `name count` for a single sample when `label` is
/// empty.
std::string counter_text(std::string_view name, std::string_view help, std::string_view label,
                         std::initializer_list<std::pair<std::string_view, std::uint64_t>> samples);
/// The jobs-by-state gauge (`shadelab_jobs{state=...}`).
std::string jobs_by_state_text(const std::array<std::size_t, 5>& counts);

}  // namespace shadelab::server
