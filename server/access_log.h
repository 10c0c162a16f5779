#pragma once
/// \file
/// The access log: one JSON line per request on stdout. I/O threads append to a buffer; one
/// writer thread writes and flushes whatever has gathered, so that under load many lines go out
/// in one write(2) instead of one system call per request, and a line still appears within
/// milliseconds when the server is quiet.

#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

namespace shadelab::server {

class AccessLog {
public:
    /// Writes to `out` (not owned) from a thread of its own.
    explicit AccessLog(std::FILE* out);
    /// flush(), then stops the writer.
    ~AccessLog();
    AccessLog(const AccessLog&) = delete;
    AccessLog& operator=(const AccessLog&) = delete;

    /// Appends one line (`line` without its newline). Thread-safe, does not block on I/O.
    void write(std::string_view line);
    /// Returns once every line appended so far is written and flushed.
    void flush();

private:
    void loop();

    std::FILE* out_;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::condition_variable written_;
    std::string pending_;
    std::uint64_t appended_ = 0;  ///< lines appended
    std::uint64_t flushed_ = 0;   ///< lines written and flushed
    bool stop_ = false;
    std::thread writer_;
};

}  // namespace shadelab::server
