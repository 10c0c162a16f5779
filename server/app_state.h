#pragma once
/// \file
/// What every session and route shares: the configuration, the work queue, the jobs, the
/// metrics, the drain flag. Owned by Server; lives until the last session has ended.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string_view>

#include "core/common/thread_pool.h"
#include "server/access_log.h"
#include "server/config.h"
#include "server/job_store.h"
#include "server/metrics.h"
#include "server/work_queue.h"

namespace shadelab::server {

/// The header every response carries with the service version.
inline constexpr std::string_view kVersionHeader = "X-Shadelab-Version";

struct AppState {
    explicit AppState(ServerConfig c)
        : config(std::move(c)),
          compute(static_cast<std::size_t>(config.compute_threads)),
          jobs(config.job_ttl, config.job_memory),
          queue(config.queue_depth, config.workers, &compute, config.simd) {}

    const ServerConfig config;
    /// The one pool that runs the parallel loops of every render: however many workers render
    /// at once, at most compute_threads threads compute (the workers wait on it).
    core::ThreadPool compute;
    JobStore jobs;   ///< before `queue`: the workers' closures point into it
    WorkQueue queue;
    Metrics metrics;
    std::atomic<bool> draining{false};
    /// Requests read and not yet answered (the drain waits for them).
    std::atomic<std::int64_t> in_flight{0};
    std::atomic<std::uint64_t> connections_accepted{0};
    std::atomic<std::int64_t> connections_open{0};
    /// The access-log lines on stdout.
    AccessLog access_log{stdout};
};

}  // namespace shadelab::server
