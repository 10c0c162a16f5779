#pragma once
/// \file
/// A fixed pool of worker threads behind the Executor interface. A loop started from outside the
/// pool hands its items to the workers and waits (the caller computes nothing), so however many
/// threads start loops at once, at most `workers()` threads compute. A loop started from inside
/// one of the pool's items is helped by that worker, so nesting cannot deadlock.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "core/common/executor.h"

namespace shadelab::core {

class ThreadPool final : public Executor {
public:
    /// Starts `threads` workers (at least 1). `on_start`, when given, runs first on each worker
    /// thread with its index (0-based): the caller may name the thread or lower its priority
    /// there (core does neither itself: both are the operating system's business).
    explicit ThreadPool(std::size_t threads, std::function<void(std::size_t)> on_start = {});
    /// Stops and joins the workers. Precondition: no loop is running.
    ~ThreadPool() override;
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    [[nodiscard]] std::size_t workers() const noexcept override { return threads_.size(); }
    void parallel_for(std::size_t count, ItemFunction fn) override;

private:
    /// One loop: lives on the stack of the thread that started it until its last item is done.
    struct Loop {
        Loop(ItemFunction f, std::size_t n) : fn(f), count(n) {}
        ItemFunction fn;
        std::size_t count = 0;
        std::size_t next = 0;  ///< the first item not yet claimed (under mutex_)
        std::size_t done = 0;  ///< items finished (under mutex_)
        std::condition_variable finished;
    };

    /// Claims the next item of `loop` (mutex_ held); pops the loop once every item is claimed.
    std::size_t claim(Loop& loop);
    /// Runs item `item` of `loop` as worker `worker`, then counts it done.
    void run(Loop& loop, std::size_t item, std::size_t worker);
    void work(std::size_t worker);

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<Loop*> loops_;  ///< loops with unclaimed items, oldest first
    bool stop_ = false;
    std::vector<std::thread> threads_;
};

}  // namespace shadelab::core
