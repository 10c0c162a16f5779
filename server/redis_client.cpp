#include "server/redis_client.h"

#include <hiredis/hiredis.h>

#include <charconv>

namespace shadelab::server {

namespace {

constexpr std::chrono::milliseconds kMinBackoff{100};
constexpr std::chrono::milliseconds kMaxBackoff{5000};
/// Idle connections kept; more are opened when threads need them at once, and closed after.
constexpr std::size_t kMaxIdle = 16;

timeval to_timeval(std::chrono::milliseconds ms) {
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(ms.count() / 1000);
    tv.tv_usec = static_cast<suseconds_t>((ms.count() % 1000) * 1000);
    return tv;
}

RedisReply copy_reply(const redisReply* r) {
    RedisReply out;
    switch (r->type) {
        case REDIS_REPLY_STRING:
            out.type = RedisReply::Type::kString;
            out.str.assign(r->str, r->len);
            break;
        case REDIS_REPLY_STATUS:
            out.type = RedisReply::Type::kStatus;
            out.str.assign(r->str, r->len);
            break;
        case REDIS_REPLY_ERROR:
            out.type = RedisReply::Type::kError;
            out.str.assign(r->str, r->len);
            break;
        case REDIS_REPLY_INTEGER:
            out.type = RedisReply::Type::kInteger;
            out.integer = r->integer;
            break;
        case REDIS_REPLY_ARRAY:
            out.type = RedisReply::Type::kArray;
            out.elements.reserve(r->elements);
            for (std::size_t i = 0; i < r->elements; ++i)
                out.elements.push_back(copy_reply(r->element[i]));
            break;
        default: out.type = RedisReply::Type::kNil; break;
    }
    return out;
}

}  // namespace

const RedisReply& RedisReply::at(std::size_t i) const {
    static const RedisReply kNil;
    if (type != Type::kArray || i >= elements.size()) return kNil;
    return elements[i];
}

std::expected<RedisAddress, std::string> parse_redis_url(std::string_view url) {
    RedisAddress a;
    constexpr std::string_view kScheme = "redis://";
    if (!url.starts_with(kScheme)) return std::unexpected("must start with redis://");
    url.remove_prefix(kScheme.size());
    if (const auto at = url.rfind('@'); at != std::string_view::npos) {
        std::string_view user_info = url.substr(0, at);
        if (const auto colon = user_info.find(':'); colon != std::string_view::npos)
            a.password = std::string(user_info.substr(colon + 1));
        url.remove_prefix(at + 1);
    }
    std::string_view host_port = url.substr(0, url.find('/'));
    if (const auto slash = url.find('/'); slash != std::string_view::npos) {
        const std::string_view db = url.substr(slash + 1);
        if (!db.empty()) {
            const auto [end, ec] = std::from_chars(db.data(), db.data() + db.size(), a.db);
            if (ec != std::errc{} || end != db.data() + db.size() || a.db < 0)
                return std::unexpected("the database after / must be a number");
        }
    }
    if (const auto colon = host_port.rfind(':'); colon != std::string_view::npos) {
        const std::string_view port = host_port.substr(colon + 1);
        const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), a.port);
        if (ec != std::errc{} || end != port.data() + port.size() || a.port < 1 || a.port > 65535)
            return std::unexpected("the port must be 1..65535");
        host_port = host_port.substr(0, colon);
    }
    if (host_port.empty()) return std::unexpected("no host");
    a.host = std::string(host_port);
    return a;
}

RedisClient::RedisClient(RedisAddress address, std::chrono::milliseconds connect_timeout,
                         std::chrono::milliseconds command_timeout)
    : address_(std::move(address)), connect_timeout_(connect_timeout),
      command_timeout_(command_timeout) {}

RedisClient::~RedisClient() {
    for (redisContext* c : idle_) redisFree(c);
}

void RedisClient::mark_down(const std::string& why) {
    {
        std::lock_guard lock(mutex_);
        if (connected_.exchange(false) || next_attempt_ <= std::chrono::steady_clock::now()) {
            next_attempt_ = std::chrono::steady_clock::now() + backoff_;
            backoff_ = std::min(backoff_ * 2, kMaxBackoff);
        }
        ++losses_;
        last_error_ = why;
        // Every idle connection went to the same server: drop them all.
        for (redisContext* c : idle_) redisFree(c);
        idle_.clear();
    }
    tell_state();
}

void RedisClient::tell_state() {
    if (!listener_) return;
    // The state is read under the listener's lock: of two threads that changed it, the one
    // that tells last tells what holds now, so the last line is never stale.
    std::lock_guard told_lock(listener_mutex_);
    bool up = false;
    std::string why;
    {
        std::lock_guard lock(mutex_);
        up = connected_.load();
        if (!up) why = last_error_;
    }
    const int now = up ? 1 : 2;
    if (told_ == now) return;
    told_ = now;
    listener_(up, why);
}

std::expected<redisContext*, std::string> RedisClient::open() {
    redisContext* c = redisConnectWithTimeout(address_.host.c_str(), address_.port,
                                              to_timeval(connect_timeout_));
    if (c == nullptr) return std::unexpected("cannot allocate a Redis connection");
    if (c->err != 0) {
        std::string why = c->errstr;
        redisFree(c);
        return std::unexpected("cannot connect to Redis: " + why);
    }
    redisSetTimeout(c, to_timeval(command_timeout_));
    redisEnableKeepAlive(c);
    auto setup = [&](std::vector<const char*> argv) -> std::string {
        auto* r = static_cast<redisReply*>(
            redisCommandArgv(c, static_cast<int>(argv.size()), argv.data(), nullptr));
        if (r == nullptr) return std::string("Redis: ") + c->errstr;
        std::string err = r->type == REDIS_REPLY_ERROR ? std::string(r->str, r->len) : "";
        freeReplyObject(r);
        return err;
    };
    std::string err;
    if (!address_.password.empty()) err = setup({"AUTH", address_.password.c_str()});
    if (err.empty() && address_.db != 0) {
        const std::string db = std::to_string(address_.db);
        err = setup({"SELECT", db.c_str()});
    }
    if (!err.empty()) {
        redisFree(c);
        return std::unexpected(err);
    }
    return c;
}

std::expected<RedisReply, std::string> RedisClient::command(
    const std::vector<std::string_view>& args, std::chrono::milliseconds timeout) {
    std::vector<const char*> argv;
    std::vector<std::size_t> lens;
    argv.reserve(args.size());
    lens.reserve(args.size());
    for (auto a : args) {
        argv.push_back(a.data());
        lens.push_back(a.size());
    }
    // A pooled connection may have died with a restart of Redis: one retry on a fresh one.
    for (int attempt = 0; attempt < 2; ++attempt) {
        redisContext* c = nullptr;
        bool fresh = false;
        std::uint64_t losses = 0;
        {
            std::lock_guard lock(mutex_);
            losses = losses_;
            if (!idle_.empty()) {
                c = idle_.back();
                idle_.pop_back();
            } else if (!connected_.load() &&
                       std::chrono::steady_clock::now() < next_attempt_) {
                return std::unexpected("Redis is unreachable; reconnecting");
            }
        }
        if (c == nullptr) {
            auto opened = open();
            if (!opened) {
                mark_down(opened.error());
                return std::unexpected(opened.error());
            }
            c = *opened;
            fresh = true;
            bool changed = false;
            {
                std::lock_guard lock(mutex_);
                if (!connected_.exchange(true)) {
                    changed = true;
                    backoff_ = kMinBackoff;
                    if (ever_connected_.exchange(true)) reconnects_.fetch_add(1);
                }
                losses = losses_;
            }
            if (changed) tell_state();
        }
        if (timeout.count() > 0) redisSetTimeout(c, to_timeval(timeout));
        auto* r = static_cast<redisReply*>(redisCommandArgv(
            c, static_cast<int>(argv.size()), argv.data(), lens.data()));
        if (r == nullptr) {
            std::string why = std::string("Redis: ") + c->errstr;
            redisFree(c);
            if (fresh || attempt == 1) {
                mark_down(why);
                return std::unexpected(why);
            }
            continue;
        }
        RedisReply reply = copy_reply(r);
        freeReplyObject(r);
        if (timeout.count() > 0) redisSetTimeout(c, to_timeval(command_timeout_));
        {
            // Back to the pool unless a failure was counted since it was taken: then it may go
            // to a server that is gone, like the idle ones dropped then.
            std::lock_guard lock(mutex_);
            if (losses == losses_ && idle_.size() < kMaxIdle) {
                idle_.push_back(c);
                c = nullptr;
            }
        }
        if (c != nullptr) redisFree(c);
        return reply;
    }
    return std::unexpected("Redis: unreachable");
}

}  // namespace shadelab::server
