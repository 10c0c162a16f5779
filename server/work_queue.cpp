#include "server/work_queue.h"

#include <algorithm>

#include "server/thread_roles.h"

namespace shadelab::server {

WorkQueue::WorkQueue(std::size_t capacity, int workers, core::Executor* compute, core::Simd simd,
                     std::function<void()> on_idle)
    : capacity_(capacity), compute_(compute), simd_(simd), on_idle_(std::move(on_idle)) {
    workers_.reserve(static_cast<std::size_t>(workers));
    for (int i = 0; i < workers; ++i)
        workers_.emplace_back([this, i] {
            enter_thread_role(ThreadRole::kWorker, static_cast<std::size_t>(i));
            worker_loop();
        });
    watchdog_ = std::thread([this] {
        enter_thread_role(ThreadRole::kWatchdog, 0);
        watchdog_loop();
    });
}

WorkQueue::~WorkQueue() { join(); }

bool WorkQueue::try_submit(std::shared_ptr<WorkItem> item) {
    bool wake_watchdog = false;
    {
        std::lock_guard lock(mutex_);
        if (closed_ || queue_.size() >= capacity_) return false;
        // The watchdog watches running items only; this one's deadline matters once it starts,
        // and is checked again then. Waking it now is needed only if it sleeps past that.
        wake_watchdog = item->deadline() < watchdog_next_;
        queue_.push_back(std::move(item));
    }
    work_ready_.notify_one();
    if (wake_watchdog) watchdog_wake_.notify_one();
    return true;
}

std::size_t WorkQueue::depth() const {
    std::lock_guard lock(mutex_);
    return queue_.size();
}

std::size_t WorkQueue::running() const {
    std::lock_guard lock(mutex_);
    return running_.size();
}

bool WorkQueue::idle() const {
    std::lock_guard lock(mutex_);
    return queue_.empty() && running_.empty();
}

bool WorkQueue::remove(const std::shared_ptr<WorkItem>& item) {
    bool now_idle = false;
    {
        std::lock_guard lock(mutex_);
        auto it = std::find(queue_.begin(), queue_.end(), item);
        if (it == queue_.end()) return false;
        queue_.erase(it);
        now_idle = queue_.empty() && running_.empty();
    }
    if (now_idle && on_idle_) on_idle_();
    return true;
}

void WorkQueue::close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
}

void WorkQueue::join() {
    {
        std::lock_guard lock(mutex_);
        closed_ = true;
        stopping_ = true;
    }
    work_ready_.notify_all();
    watchdog_wake_.notify_all();
    for (auto& t : workers_)
        if (t.joinable()) t.join();
    if (watchdog_.joinable()) watchdog_.join();
}

void WorkQueue::worker_loop() {
    for (;;) {
        std::shared_ptr<WorkItem> item;
        bool wake_watchdog = false;
        {
            std::unique_lock lock(mutex_);
            // Stopping still drains the queue: queued work finishes (SIGTERM contract).
            work_ready_.wait(lock, [this] { return !queue_.empty() || stopping_; });
            if (queue_.empty()) return;
            item = std::move(queue_.front());
            queue_.pop_front();
            running_.push_back(item);
            wake_watchdog = item->deadline() < watchdog_next_;
        }
        if (wake_watchdog) watchdog_wake_.notify_one();
        // An item that waited past its deadline is not started: run() sees it canceled.
        if (WorkItem::Clock::now() >= item->deadline()) item->mark_timed_out();
        // run() is the closure of the route or the job store; both catch everything, but a
        // worker must never die, so catch here too.
        try {
            item->control().set_executor(compute_);
            item->control().set_simd(simd_);
            item->run();
        } catch (...) {
        }
        bool now_idle = false;
        bool last = false;
        {
            std::lock_guard lock(mutex_);
            running_.erase(std::find(running_.begin(), running_.end(), item));
            now_idle = queue_.empty() && running_.empty();
            last = stopping_ && now_idle;
        }
        // A finished item needs no watching; the watchdog is woken only to let it exit.
        if (last) watchdog_wake_.notify_one();
        if (now_idle && on_idle_) on_idle_();
    }
}

void WorkQueue::watchdog_loop() {
    std::unique_lock lock(mutex_);
    while (!(stopping_ && queue_.empty() && running_.empty())) {
        // Wake at the earliest deadline of running work, or when something is queued.
        auto next = WorkItem::Clock::now() + std::chrono::milliseconds(200);
        for (const auto& item : running_) {
            if (item->timed_out()) continue;
            next = std::min(next, item->deadline());
        }
        watchdog_next_ = next;
        watchdog_wake_.wait_until(lock, next);
        const auto now = WorkItem::Clock::now();
        for (const auto& item : running_)
            if (!item->timed_out() && now >= item->deadline()) item->mark_timed_out();
    }
}

}  // namespace shadelab::server
