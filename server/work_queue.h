#pragma once
/// \file
/// The one bounded queue that feeds the worker threads. Synchronous routes and jobs both submit
/// here; a full queue refuses at once (the route answers 503 + Retry-After), it never waits.
/// A watchdog cancels work past its deadline cooperatively (through its RunControl).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/run_control.h"

namespace shadelab::server {

/// One unit of work. `run` executes on a worker thread; it must poll `control` (the Task does)
/// and read `timed_out()` to tell a deadline from a cancel.
class WorkItem {
public:
    using Clock = std::chrono::steady_clock;
    WorkItem(Clock::time_point deadline, std::function<void(WorkItem&)> run)
        : deadline_(deadline), run_(std::move(run)) {}

    core::RunControl& control() noexcept { return control_; }
    [[nodiscard]] Clock::time_point deadline() const noexcept { return deadline_; }
    /// True once the watchdog (or the worker, for an item dequeued late) hit the deadline.
    [[nodiscard]] bool timed_out() const noexcept { return timed_out_.load(); }
    void mark_timed_out() noexcept {
        timed_out_.store(true);
        control_.request_cancel();
    }
    void run() {
        if (run_) run_(*this);
    }
    /// Drops the work and what it holds, for an item taken out of the queue that will not run.
    void discard() { run_ = nullptr; }

private:
    core::RunControl control_;
    Clock::time_point deadline_;
    std::atomic<bool> timed_out_{false};
    std::function<void(WorkItem&)> run_;
};

class WorkQueue {
public:
    /// Starts `workers` threads and the deadline watchdog. `capacity` bounds the waiting items.
    /// Every item runs with `compute` (not owned; the pool its parallel loops share, null: none)
    /// and `simd` in its RunControl. `on_idle` (if set) is called, without the queue's lock held,
    /// each time the queue becomes idle (an item ended or was removed, nothing else waits or
    /// runs).
    WorkQueue(std::size_t capacity, int workers, core::Executor* compute = nullptr,
              core::Simd simd = core::Simd::kAuto, std::function<void()> on_idle = {});
    /// Runs close() and join().
    ~WorkQueue();
    WorkQueue(const WorkQueue&) = delete;
    WorkQueue& operator=(const WorkQueue&) = delete;

    /// Queues `item`; false (and nothing queued) when the queue is full or closed.
    [[nodiscard]] bool try_submit(std::shared_ptr<WorkItem> item);
    /// Takes a waiting item out of the queue (a canceled job); false when it is not waiting.
    /// After true no worker will run it.
    bool remove(const std::shared_ptr<WorkItem>& item);
    /// Items waiting for a worker.
    [[nodiscard]] std::size_t depth() const;
    [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
    [[nodiscard]] bool full() const { return depth() >= capacity_; }
    /// Items being run now.
    [[nodiscard]] std::size_t running() const;
    /// Nothing waiting and nothing running.
    [[nodiscard]] bool idle() const;
    /// Refuses new items; queued ones still run.
    void close();
    /// close(), lets the queued items run, then stops and joins the threads.
    void join();

private:
    void worker_loop();
    void watchdog_loop();

    const std::size_t capacity_;
    core::Executor* const compute_;
    const core::Simd simd_;
    const std::function<void()> on_idle_;
    mutable std::mutex mutex_;
    std::condition_variable work_ready_;
    std::condition_variable watchdog_wake_;
    std::deque<std::shared_ptr<WorkItem>> queue_;
    std::vector<std::shared_ptr<WorkItem>> running_;
    bool closed_ = false;
    bool stopping_ = false;
    /// When the watchdog wakes next on its own (guarded by mutex_; min() until it first sleeps,
    /// and it scans everything before it does). Submitting or starting an item notifies it only
    /// when the item's deadline is earlier: waking it for every item cost three futex calls and
    /// three context switches per request.
    WorkItem::Clock::time_point watchdog_next_ = WorkItem::Clock::time_point::min();
    std::vector<std::thread> workers_;
    std::thread watchdog_;
};

}  // namespace shadelab::server
