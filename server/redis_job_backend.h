#pragma once
/// \file
/// Jobs in Redis (`--redis URL`): every replica's workers take work from one stream through one
/// consumer group, and any replica serves any job.
///
/// Keys (prefix `shadelab:` by default):
/// - `jobs` — the stream; an entry is `{id}`. Group `workers`; each replica is one consumer.
/// - `job:{id}` — a hash: kind, state, progress, times (ms since the epoch), the request (until
///   the job finishes), PNG level, ETag, error (problem JSON), result (serialize_result), the
///   stream entry, `runs` (attempts started), `writes` (results written: 1 for a finished job).
/// - `idem:{key}` — "fingerprint\nid" of an Idempotency-Key, with the job's retention.
/// - `finished` (zset by finish time), `sizes` (hash id -> "bytes"), `bytes` (their sum),
///   `counts` (hash state -> jobs), `queued-bytes` (request bytes of unfinished jobs).
///
/// Every change of state is one Lua script, so replicas never see half of one: a submit checks
/// the key, creates the hash and adds the entry; a finish writes the result only when the job is
/// still unfinished (a job whose worker was presumed dead and ran twice is finished once), acks
/// and deletes the entry, and evicts the oldest finished jobs past the bytes bound. A job whose
/// worker died stays pending in the group; after `--redis-visibility-timeout` without a
/// heartbeat another replica takes it over with XAUTOCLAIM and runs it. Running jobs refresh
/// their entry's idle time (XCLAIM to themselves) and publish their progress every 250 ms, and
/// read their state then too: a cancel from any replica stops them.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <unordered_map>

#include "server/admission.h"
#include "server/config.h"
#include "server/job_backend.h"
#include "server/redis_client.h"
#include "server/result_cache.h"
#include "server/work_queue.h"

namespace shadelab::server {

class Metrics;

class RedisJobBackend final : public JobBackend {
public:
    /// `redis`, `queue`, `cache`, `metrics` and `admission` must outlive the backend. A job is
    /// taken from the stream only when its estimated memory (carried by its entry) fits
    /// `admission` (the replica's memory budget; null: no check); one that does not fit is put
    /// back at the stream's tail.
    RedisJobBackend(const ServerConfig& config, RedisClient& redis, WorkQueue& queue,
                    ResultCache& cache, Metrics& metrics, Admission* admission = nullptr);
    ~RedisJobBackend() override;

    Submitted submit(JobSubmission s) override;
    std::expected<std::optional<JobView>, api::Problem> get(const std::string& id,
                                                             bool with_result) override;
    ChangeStatus cancel(const std::string& id, std::optional<JobView>& view) override;
    ChangeStatus forget(const std::string& id) override;
    /// The housekeeping thread sweeps (a Redis call must not run on an I/O thread).
    void sweep() override {}
    [[nodiscard]] bool ready() const override;
    [[nodiscard]] std::string not_ready_reason() const override;
    [[nodiscard]] std::string metrics_text() override;
    void start() override;
    void stop_taking() override;
    void stop() override;

    /// This replica's consumer name in the group (also in X-Shadelab-Replica).
    [[nodiscard]] const std::string& consumer() const noexcept { return consumer_; }

private:
    struct Running {
        std::string id;
        std::string entry;
        std::shared_ptr<WorkItem> item;
    };

    std::string key(std::string_view name) const { return prefix_ + std::string(name); }
    std::string job_key(std::string_view id) const { return prefix_ + "job:" + std::string(id); }
    void ensure_group();
    void fetch_loop();
    void housekeeping_loop();
    /// Takes one entry (claimed or new); false when there was none or Redis failed.
    bool take_one();
    struct EntryFields {
        std::string id;
        std::uint64_t bytes = 0;  ///< estimated memory of the job; 0: not given
    };
    /// The id and estimate of a stream entry's fields; nullopt without an id.
    static std::optional<EntryFields> entry_fields(const RedisReply& fields);
    /// Starts the entry if its estimate fits the budget, else puts it back (false).
    bool admit_entry(const std::string& entry, const EntryFields& fields, bool reclaimed);
    void start_entry(const std::string& entry, const std::string& id,
                     std::shared_ptr<Reservation> reservation);
    void run_job(const std::string& entry, const std::string& id, WorkItem& item);
    void heartbeat();
    void sweep_redis();
    std::optional<JobView> view_from(const std::string& id, const RedisReply& fields,
                                     bool with_result) const;

    const ServerConfig& config_;
    RedisClient& redis_;
    WorkQueue& queue_;
    ResultCache& cache_;
    Metrics& metrics_;
    Admission* admission_;
    const std::string prefix_;
    const std::string consumer_;
    std::atomic<bool> group_ready_{false};
    std::atomic<bool> taking_{false};
    std::atomic<bool> stopping_{false};
    std::mutex mutex_;
    std::condition_variable wake_;
    std::unordered_map<std::string, Running> running_;  ///< by stream entry
    std::thread fetcher_;
    std::thread housekeeper_;
    std::atomic<std::uint64_t> reclaimed_{0};
    std::atomic<std::uint64_t> requeued_{0};
    std::atomic<bool> budget_full_{false};
    std::atomic<std::uint64_t> taken_{0};
    std::atomic<std::uint64_t> finished_here_{0};
    std::atomic<std::uint64_t> duplicate_finishes_{0};
    std::mt19937_64 rng_;
    std::mutex rng_mutex_;
};

}  // namespace shadelab::server
