#include "core/common/thread_pool.h"

#include <algorithm>

namespace shadelab::core {

namespace {

/// The pool and worker index of the calling thread, when it is one of a pool's workers: a loop
/// started inside an item is helped by its own worker instead of waiting on it.
struct WorkerIdentity {
    const void* pool = nullptr;
    std::size_t index = 0;
};
thread_local WorkerIdentity current_worker;

}  // namespace

ThreadPool::ThreadPool(std::size_t threads, std::function<void(std::size_t)> on_start) {
    const std::size_t n = std::max<std::size_t>(1, threads);
    threads_.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
        threads_.emplace_back([this, i, on_start] {
            if (on_start) on_start(i);
            work(i);
        });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
}

std::size_t ThreadPool::claim(Loop& loop) {
    const std::size_t item = loop.next++;
    if (loop.next == loop.count) loops_.erase(std::find(loops_.begin(), loops_.end(), &loop));
    return item;
}

void ThreadPool::run(Loop& loop, std::size_t item, std::size_t worker) {
    loop.fn(item, worker);
    std::lock_guard lock(mutex_);
    if (++loop.done == loop.count) loop.finished.notify_all();
}

void ThreadPool::parallel_for(std::size_t count, ItemFunction fn) {
    if (count == 0) return;
    Loop loop(fn, count);
    std::unique_lock lock(mutex_);
    loops_.push_back(&loop);
    if (count == 1)
        wake_.notify_one();
    else
        wake_.notify_all();
    if (current_worker.pool == this) {
        // Inside one of our items: this worker takes items of its own loop too.
        while (loop.next < loop.count) {
            const std::size_t item = claim(loop);
            lock.unlock();
            run(loop, item, current_worker.index);
            lock.lock();
        }
    }
    loop.finished.wait(lock, [&] { return loop.done == loop.count; });
}

void ThreadPool::work(std::size_t worker) {
    current_worker = {this, worker};
    std::unique_lock lock(mutex_);
    for (;;) {
        wake_.wait(lock, [&] { return stop_ || !loops_.empty(); });
        if (stop_ && loops_.empty()) return;
        Loop& loop = *loops_.front();
        const std::size_t item = claim(loop);
        lock.unlock();
        run(loop, item, worker);
        lock.lock();
    }
}

}  // namespace shadelab::core
