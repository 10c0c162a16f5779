#pragma once
/// \file
/// A small synchronous Redis client over hiredis (Debian's libhiredis-dev): a pool of
/// connections shared by the threads of one replica, commands as argument vectors (binary safe),
/// replies copied out of hiredis at once. When Redis cannot be reached the client fails fast
/// (no command waits longer than its timeout) and reconnects with exponential backoff
/// (100 ms doubling to 5 s): callers answer 503 meanwhile, `connected()` feeds /readyz, and a
/// callback hears every change of it (the service prints it as an event line).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <expected>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct redisContext;

namespace shadelab::server {

/// One reply, owned (hiredis's reply object is freed when this is made).
struct RedisReply {
    enum class Type { kNil, kString, kStatus, kInteger, kArray, kError };
    Type type = Type::kNil;
    std::string str;              ///< kString, kStatus, kError
    long long integer = 0;        ///< kInteger
    std::vector<RedisReply> elements;  ///< kArray

    [[nodiscard]] bool nil() const noexcept { return type == Type::kNil; }
    [[nodiscard]] bool error() const noexcept { return type == Type::kError; }
    /// The element at `i`, or a shared nil when out of range or not an array.
    [[nodiscard]] const RedisReply& at(std::size_t i) const;
};

/// Where Redis is: `redis://[:password@]host[:port][/db]`.
struct RedisAddress {
    std::string host = "127.0.0.1";
    int port = 6379;
    std::string password;
    int db = 0;
};

/// Parses a redis:// URL; an error text naming what is wrong.
std::expected<RedisAddress, std::string> parse_redis_url(std::string_view url);

class RedisClient {
public:
    /// `command_timeout` bounds every command but blocking reads (their own timeout).
    RedisClient(RedisAddress address, std::chrono::milliseconds connect_timeout,
                std::chrono::milliseconds command_timeout);
    ~RedisClient();
    RedisClient(const RedisClient&) = delete;
    RedisClient& operator=(const RedisClient&) = delete;

    /// Runs one command. Error text when Redis is unreachable (connection refused, timed out,
    /// lost, or backing off before the next attempt); a Redis error reply is returned as a
    /// reply of type kError, not as an error. `timeout` > 0 replaces the command timeout (for
    /// blocking reads such as XREADGROUP BLOCK).
    std::expected<RedisReply, std::string> command(const std::vector<std::string_view>& args,
                                                   std::chrono::milliseconds timeout = {});

    /// Called when `connected()` changes: `up`, and when down the failure's text. The first
    /// outcome (connected or not) is a change too. Calls never overlap and come in the order of
    /// the changes; the last one always tells the current state (a change undone before its
    /// call is not told). Runs on the thread of the command that saw the change, before that
    /// command returns, so a state read after the call is at least as new. Set it before the
    /// first command; it must not run commands.
    using StateListener = std::function<void(bool up, const std::string& why)>;
    void on_state_change(StateListener listener) { listener_ = std::move(listener); }

    /// True from a connection made to Redis until a command fails to reach it; false before
    /// the first connection and from a failure until a reconnect.
    [[nodiscard]] bool connected() const noexcept { return connected_.load(); }
    /// Connections made after a loss (for /metrics).
    [[nodiscard]] std::uint64_t reconnects() const noexcept { return reconnects_.load(); }

private:
    struct Connection;
    std::expected<redisContext*, std::string> open();
    /// Counts a failure to reach Redis: not connected, the next attempt after the backoff, the
    /// idle connections dropped (they went to the same server); then tells the listener.
    void mark_down(const std::string& why);
    /// Tells the listener the current state if it is not the one told last.
    void tell_state();

    const RedisAddress address_;
    const std::chrono::milliseconds connect_timeout_;
    const std::chrono::milliseconds command_timeout_;
    std::mutex mutex_;
    std::vector<redisContext*> idle_;
    std::chrono::steady_clock::time_point next_attempt_{};
    std::chrono::milliseconds backoff_{100};
    /// Failures counted; a connection taken before the latest one goes back to no pool and
    /// cannot mark the client connected (only a new connection does after a loss).
    std::uint64_t losses_ = 0;
    std::string last_error_;  ///< of the latest failure (under mutex_)
    StateListener listener_;
    std::mutex listener_mutex_;
    /// The state told last: 0 nothing yet, 1 up, 2 down (under listener_mutex_).
    int told_ = 0;
    std::atomic<bool> connected_{false};
    std::atomic<bool> ever_connected_{false};
    std::atomic<std::uint64_t> reconnects_{0};
};

}  // namespace shadelab::server
