#pragma once
/// \file
/// The server's configuration: listen address, threads, queue, the limits of the v1 API ("Default
/// limits"). Every field is a flag of `shadelab serve` and the environment variable of the same
/// name (`--body-limit` / `SHADELAB_BODY_LIMIT`); flags win over the environment.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "api/limits.h"
#include "api/operation.h"
#include "core/common/simd.h"

namespace shadelab::server {

/// How a body becomes a Task; api::prepare in production. Tests substitute a task they control
/// (one that blocks until released) to hold workers busy deterministically.
using PrepareFn =
    std::function<api::Prepared(api::Kind, const nlohmann::json&, const api::Limits&)>;

struct ServerConfig {
    std::string host = "127.0.0.1";  ///< listen address (the Docker image sets 0.0.0.0)
    std::uint16_t port = 8080;       ///< 0 picks an ephemeral port
    int io_threads = 0;              ///< 0: from the core count
    int workers = 0;                 ///< 0: from the core count
    int compute_threads = 0;         ///< threads of the render pool; 0: the core count
    core::Simd simd = core::Simd::kAuto;  ///< the renderer's loops (`--simd`)
    std::size_t queue_depth = 64;    ///< waiting work items (running ones not counted)
    std::uint64_t body_limit = 8ull << 20;   ///< bytes of one request body
    std::uint32_t header_limit = 16u << 10;  ///< bytes of the request line and all headers
    std::uint32_t url_limit = 8u << 10;  ///< bytes of the target of GET /v1/render.png, fill.png
    std::chrono::milliseconds header_timeout{10'000};  ///< whole header, from its first byte
    std::chrono::milliseconds body_timeout{30'000};    ///< whole body, after the header
    std::chrono::milliseconds idle_timeout{30'000};    ///< keep-alive wait for the next request
    std::chrono::milliseconds write_timeout{30'000};   ///< one response to a slow reader
    std::chrono::milliseconds job_deadline{30'000};    ///< from submission to the end of a run
    std::chrono::milliseconds job_ttl{600'000};        ///< finished jobs are kept this long
    std::uint64_t job_memory = 512ull << 20;  ///< bytes of finished jobs' results kept
    /// Bytes of admitted work (queued and running: inputs, buffers, outputs) and kept results
    /// together; work that would pass it is a 503 at once. 896 MiB admits the largest render
    /// the default limits allow (4096 x 4096 and 2 M faces, estimated 921 MB) and keeps the
    /// process under 1 GiB (server/README.md: the margin).
    std::uint64_t memory_budget = 896ull << 20;
    std::chrono::milliseconds drain_timeout{30'000};   ///< SIGTERM: finish work within this
    /// SIGTERM, embedded jobs: after the work ended, wait this long at most for clients to fetch
    /// the finished jobs' outcomes (0: exit at once; never past drain_timeout; no effect with
    /// Redis, whose results outlive the process).
    std::chrono::milliseconds drain_linger{10'000};
    bool access_log = true;          ///< one JSON line per request on stdout
    /// Jobs in Redis (`redis://host:port[/db]`); empty: the embedded in-memory store.
    std::string redis_url;
    std::string redis_prefix = "shadelab:";  ///< key prefix (several services on one Redis)
    /// A job whose worker sent no heartbeat this long is taken over by another replica.
    std::chrono::milliseconds redis_visibility_timeout{10'000};
    std::uint64_t redis_queue_bytes = 256ull << 20;  ///< request bytes of unfinished Redis jobs
    std::string replica_id;          ///< X-Shadelab-Replica and the consumer name; "" host:pid
    std::uint64_t cache_bytes = 64ull << 20;         ///< in-process result cache; 0 disables it
    std::uint64_t cache_fleet_bytes = 256ull << 20;  ///< the Redis tier of the cache
    std::chrono::milliseconds cache_fleet_ttl{3'600'000};  ///< entries of the Redis tier
    api::Limits limits;
    PrepareFn prepare = api::prepare;
};

/// Adds the options of ServerConfig (flag and SHADELAB_* environment variable) to `command`.
void add_server_options(CLI::App& command, ServerConfig& config);

/// Resolves the automatic thread counts (0 -> from std::thread::hardware_concurrency()).
void resolve_thread_counts(ServerConfig& config);

}  // namespace shadelab::server
