#pragma once
/// \file
/// The HTTP service as one object: I/O threads (one event loop each) running the listener and
/// sessions, the worker pool behind the work queue, the job sweeper, and the drain on shutdown.
/// Tests run it in-process on an ephemeral port; `shadelab serve` runs it until SIGTERM/SIGINT.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "server/app_state.h"
#include "server/beast.h"
#include "server/config.h"
#include "server/router.h"

namespace shadelab::server {

class Listener;

class Server {
public:
    /// Thread counts of 0 are resolved from the core count.
    explicit Server(ServerConfig config);
    /// Stops everything (without a drain) if still running.
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    /// Binds, listens and starts the threads; returns the bound port. `on_bound` runs after the
    /// bind and before any request can be served (the listening line goes out first). Throws
    /// boost::system::system_error when the address cannot be bound.
    std::uint16_t start(const std::function<void(std::uint16_t)>& on_bound = {});
    /// SIGTERM behaviour: stop accepting, report not ready, refuse new work; queued and running
    /// work goes on. Thread-safe, idempotent.
    void begin_drain();
    /// After begin_drain(): waits until no request is in flight and the queue is idle, then (the
    /// drain linger) until every kept embedded job's outcome was fetched or the linger passes,
    /// all within the drain timeout. True when the work finished (whether or not every result
    /// was fetched), false at the drain timeout.
    bool wait_drained();
    /// Stops the I/O threads and the workers, and joins them.
    void stop();

    /// Blocks SIGTERM and SIGINT in the calling thread and in every thread it starts later; call
    /// before start() when run_until_signal() is to receive them.
    static void block_shutdown_signals();
    /// Blocks until SIGTERM or SIGINT, then drains and stops. Returns the exit code (0).
    int run_until_signal();

    [[nodiscard]] std::uint16_t port() const noexcept { return port_; }
    [[nodiscard]] const std::string& host() const noexcept { return app_->config.host; }
    AppState& state() noexcept { return *app_; }

private:
    void sweep_loop();

    std::unique_ptr<AppState> app_;
    Router router_;
    /// One event loop per I/O thread, each run by its thread alone: a connection lives on one
    /// loop, so its handlers never run concurrently and need no strand, and the loops share no
    /// scheduler lock. (One io_context run by N threads cost a strand hand-off per handler and
    /// contention on the shared scheduler.)
    std::vector<std::unique_ptr<net::io_context>> loops_;
    /// Keeps each loop running while it has no connection yet (run() returns when idle).
    std::vector<net::executor_work_guard<net::io_context::executor_type>> keep_running_;
    std::shared_ptr<Listener> listener_;
    std::unique_ptr<net::steady_timer> sweeper_;
    std::vector<std::thread> threads_;
    std::uint16_t port_ = 0;
    bool stopped_ = false;
};

}  // namespace shadelab::server
