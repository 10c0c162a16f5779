#include "server/server.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <pthread.h>

#include "server/listener.h"
#include "server/thread_roles.h"

namespace shadelab::server {

namespace {

ServerConfig resolved(ServerConfig config) {
    resolve_thread_counts(config);
    return config;
}

}  // namespace

Server::Server(ServerConfig config)
    : app_(std::make_unique<AppState>(resolved(std::move(config)))),
      router_(*app_) {
    for (int i = 0; i < app_->config.io_threads; ++i)
        loops_.push_back(std::make_unique<net::io_context>(1));
}

Server::~Server() { stop(); }

std::uint16_t Server::start(const std::function<void(std::uint16_t)>& on_bound) {
    const auto address = net::ip::make_address(app_->config.host);
    std::vector<net::io_context*> loops;
    for (auto& loop : loops_) loops.push_back(loop.get());
    listener_ = std::make_shared<Listener>(std::move(loops),
                                           tcp::endpoint(address, app_->config.port), *app_,
                                           router_);
    port_ = listener_->port();
    if (on_bound) on_bound(port_);
    listener_->start();
    sweeper_ = std::make_unique<net::steady_timer>(*loops_.front());
    sweep_loop();
    app_->jobs->start();
    for (std::size_t i = 0; i < loops_.size(); ++i) {
        keep_running_.push_back(net::make_work_guard(*loops_[i]));
        threads_.emplace_back([&loop = *loops_[i], i] {
            enter_thread_role(ThreadRole::kIo, i);
            loop.run();
        });
    }
    return port_;
}

void Server::sweep_loop() {
    sweeper_->expires_after(std::chrono::seconds(1));
    sweeper_->async_wait([this](beast::error_code ec) {
        if (ec) return;
        app_->jobs->sweep();
        sweep_loop();
    });
}

void Server::begin_drain() {
    if (app_->draining.exchange(true)) return;
    // The listener stays open until stop(): status and results of jobs stay fetchable on new
    // connections while the work finishes (new work is 503, every answer closes its connection).
    // The job backend takes no more work from elsewhere (Redis: the stream).
    app_->jobs->stop_taking();
    app_->queue.close();
}

bool Server::wait_drained() {
    // Each wait is woken when the last request in flight is answered, the queue runs dry or an
    // unfetched result is fetched, deleted or evicted (no polling).
    const auto deadline = std::chrono::steady_clock::now() + app_->config.drain_timeout;
    auto work_done = [this] { return app_->in_flight.load() == 0 && app_->queue.idle(); };
    if (!app_->idle.wait_until(deadline, work_done)) return false;
    // The linger: results of embedded jobs that no client fetched yet are lost with the process;
    // give their clients --drain-linger from the end of the work (0 with Redis: nothing waits).
    if (app_->config.drain_linger.count() > 0 && app_->jobs->unfetched() > 0) {
        const auto linger_end =
            std::min(deadline, std::chrono::steady_clock::now() + app_->config.drain_linger);
        app_->idle.wait_until(linger_end,
                              [&] { return app_->jobs->unfetched() == 0 && work_done(); });
        // A fetch still being answered when the linger ends is answered.
        return app_->idle.wait_until(deadline, work_done);
    }
    return true;
}

void Server::stop() {
    if (stopped_) return;
    stopped_ = true;
    if (listener_) listener_->stop();
    keep_running_.clear();
    for (auto& loop : loops_) loop->stop();
    for (auto& t : threads_)
        if (t.joinable()) t.join();
    threads_.clear();
    // Workers finish what they run (a canceled or timed-out task stops at its next poll); the
    // backend's own threads (Redis: the stream consumer, heartbeats) stop first.
    app_->jobs->stop();
    app_->queue.join();
    // Every access-log line is out before the caller prints anything after the server.
    app_->access_log.flush();
}

void Server::block_shutdown_signals() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

int Server::run_until_signal() {
    // The signals are blocked in every thread (block_shutdown_signals), so sigwait takes them.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    int signal_number = 0;
    sigwait(&set, &signal_number);
    begin_drain();
    wait_drained();
    stop();
    return 0;
}

}  // namespace shadelab::server
