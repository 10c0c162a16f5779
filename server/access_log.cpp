#include "server/access_log.h"

namespace shadelab::server {

AccessLog::AccessLog(std::FILE* out) : out_(out), writer_([this] { loop(); }) {}

AccessLog::~AccessLog() {
    flush();
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    wake_.notify_one();
    writer_.join();
}

void AccessLog::write(std::string_view line) {
    {
        std::lock_guard lock(mutex_);
        pending_.append(line);
        pending_.push_back('\n');
        ++appended_;
    }
    wake_.notify_one();
}

void AccessLog::flush() {
    std::unique_lock lock(mutex_);
    const std::uint64_t target = appended_;
    written_.wait(lock, [&] { return flushed_ >= target || stop_; });
}

void AccessLog::loop() {
    std::string batch;
    std::unique_lock lock(mutex_);
    for (;;) {
        wake_.wait(lock, [&] { return !pending_.empty() || stop_; });
        if (pending_.empty() && stop_) return;
        batch.swap(pending_);
        const std::uint64_t lines = appended_;
        lock.unlock();
        std::fwrite(batch.data(), 1, batch.size(), out_);
        std::fflush(out_);
        batch.clear();
        lock.lock();
        flushed_ = lines;
        written_.notify_all();
    }
}

}  // namespace shadelab::server
