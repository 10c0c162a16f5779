#include "server/redis_job_backend.h"

#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <cstdlib>

#include "api/json_parse.h"
#include "server/cached_run.h"
#include "server/metrics.h"

namespace shadelab::server {

namespace {

using nlohmann::json;

/// A job whose worker died this many times is failed instead of run again.
constexpr long long kMaxRuns = 3;
/// What a finished job costs besides its result (its hash, its error), as the local store counts.
constexpr std::uint64_t kJobOverhead = 1024;
/// Request bytes counted for an unfinished job besides its body.
constexpr std::size_t kQueuedOverhead = 512;
/// A finished job's hash outlives its retention by this much: the sweep removes it on time (and
/// counts it out); the expiry is the backstop when no replica runs.
constexpr long long kExpiryMarginMs = 60'000;
constexpr auto kHeartbeat = std::chrono::milliseconds(250);

/// Helpers shared by the scripts. ARGV[1] is always the key prefix. Keys are built inside the
/// scripts, so this needs a single Redis (or a primary with replicas), not Redis Cluster.
constexpr std::string_view kPrelude = R"lua(
local P = ARGV[1]
local function finish_accounting(id, from, to, now, size, request_len)
  redis.call('HINCRBY', P..'counts', from, -1)
  redis.call('HINCRBY', P..'counts', to, 1)
  redis.call('ZADD', P..'finished', now, id)
  redis.call('HSET', P..'sizes', id, size .. ' ' .. to)
  redis.call('INCRBY', P..'bytes', size)
  redis.call('DECRBY', P..'queued-bytes', request_len)
end
local function drop_finished(id)
  local v = redis.call('HGET', P..'sizes', id)
  if v then
    local sp = string.find(v, ' ', 1, true)
    redis.call('DECRBY', P..'bytes', tonumber(string.sub(v, 1, sp - 1)))
    redis.call('HINCRBY', P..'counts', string.sub(v, sp + 1), -1)
    redis.call('HDEL', P..'sizes', id)
  end
  redis.call('ZREM', P..'finished', id)
  redis.call('DEL', P..'job:'..id)
end
local function evict(now, ttl, cap)
  for i = 1, 256 do
    local oldest = redis.call('ZRANGE', P..'finished', 0, 0, 'WITHSCORES')
    if #oldest == 0 then return end
    local total = tonumber(redis.call('GET', P..'bytes') or '0')
    if total <= cap and tonumber(oldest[2]) > now - ttl then return end
    drop_finished(oldest[1])
  end
end
local function remove_entry(entry)
  if entry and entry ~= '' then
    redis.call('XACK', P..'jobs', 'workers', entry)
    redis.call('XDEL', P..'jobs', entry)
  end
end
)lua";

/// ARGV: prefix, id, kind, created ms, request, png level, etag, fingerprint, idempotency key
/// ('' none), key ttl ms, queue bytes cap, counted request bytes, estimated memory bytes (the
/// stream entry carries them, so a consumer admits the job before it takes it).
constexpr std::string_view kSubmit = R"lua(
if ARGV[9] ~= '' then
  local v = redis.call('GET', P..'idem:'..ARGV[9])
  if v then
    local nl = string.find(v, '\n', 1, true)
    if string.sub(v, 1, nl - 1) ~= ARGV[8] then return {'conflict'} end
    local old = string.sub(v, nl + 1)
    if redis.call('EXISTS', P..'job:'..old) == 1 then return {'replayed', old} end
  end
end
local queued = tonumber(redis.call('GET', P..'queued-bytes') or '0')
if queued + tonumber(ARGV[12]) > tonumber(ARGV[11]) then return {'overloaded'} end
local entry = redis.call('XADD', P..'jobs', '*', 'id', ARGV[2], 'bytes', ARGV[13])
redis.call('HSET', P..'job:'..ARGV[2], 'kind', ARGV[3], 'state', 'queued', 'progress', '0',
  'created_at', ARGV[4], 'request', ARGV[5], 'request_len', ARGV[12], 'png', ARGV[6],
  'etag', ARGV[7], 'entry', entry, 'runs', '0', 'writes', '0')
redis.call('INCRBY', P..'queued-bytes', ARGV[12])
redis.call('HINCRBY', P..'counts', 'queued', 1)
if ARGV[9] ~= '' then
  redis.call('SET', P..'idem:'..ARGV[9], ARGV[8]..'\n'..ARGV[2], 'PX', ARGV[10])
end
return {'created', ARGV[2]}
)lua";

/// ARGV: prefix, id, entry, estimated bytes. Puts a job a consumer cannot admit back at the
/// stream's tail: its entry is acked and deleted and a new one added (the job's state, runs and
/// times do not change). 0 when the entry is not the job's any more (finished, canceled, gone):
/// that stale entry is removed.
constexpr std::string_view kRequeue = R"lua(
local k = P..'job:'..ARGV[2]
remove_entry(ARGV[3])
if redis.call('HGET', k, 'entry') ~= ARGV[3] then return 0 end
local e = redis.call('XADD', P..'jobs', '*', 'id', ARGV[2], 'bytes', ARGV[4])
redis.call('HSET', k, 'entry', e)
return 1
)lua";

/// ARGV: prefix, id, now ms, consumer.
constexpr std::string_view kStart = R"lua(
local k = P..'job:'..ARGV[2]
local st = redis.call('HGET', k, 'state')
if not st then return {'gone'} end
if st ~= 'queued' and st ~= 'running' then return {'finished'} end
local runs = redis.call('HINCRBY', k, 'runs', 1)
if st == 'queued' then
  redis.call('HINCRBY', P..'counts', 'queued', -1)
  redis.call('HINCRBY', P..'counts', 'running', 1)
end
redis.call('HSET', k, 'state', 'running', 'worker', ARGV[4])
redis.call('HSETNX', k, 'started_at', ARGV[3])
local f = redis.call('HMGET', k, 'kind', 'request', 'png', 'etag')
return {'run', f[1], f[2], f[3], f[4], runs}
)lua";

/// ARGV: prefix, id, state, now ms, ttl ms, bytes cap, result ('' none), error ('' none),
/// counted bytes, consumer. 1 when this call finished the job, 0 when it was finished already.
constexpr std::string_view kFinish = R"lua(
local k = P..'job:'..ARGV[2]
local f = redis.call('HMGET', k, 'state', 'entry', 'request_len')
if not f[1] then return 0 end
if f[1] ~= 'queued' and f[1] ~= 'running' then
  redis.call('HINCRBY', k, 'late_finishes', 1)
  return 0
end
redis.call('HSET', k, 'state', ARGV[3], 'finished_at', ARGV[4], 'finished_by', ARGV[10])
if ARGV[7] ~= '' then redis.call('HSET', k, 'progress', '1', 'result', ARGV[7]) end
if ARGV[8] ~= '' then redis.call('HSET', k, 'error', ARGV[8]) end
redis.call('HINCRBY', k, 'writes', 1)
redis.call('HDEL', k, 'request')
redis.call('PEXPIRE', k, tonumber(ARGV[5]) + 60000)
finish_accounting(ARGV[2], f[1], ARGV[3], ARGV[4], ARGV[9], tonumber(f[3] or '0'))
remove_entry(f[2])
evict(tonumber(ARGV[4]), tonumber(ARGV[5]), tonumber(ARGV[6]))
return 1
)lua";

/// ARGV: prefix, id, now ms, ttl ms, bytes cap, error JSON.
constexpr std::string_view kCancel = R"lua(
local k = P..'job:'..ARGV[2]
local f = redis.call('HMGET', k, 'state', 'entry', 'request_len')
if not f[1] then return 'notfound' end
if f[1] ~= 'queued' and f[1] ~= 'running' then return 'conflict' end
redis.call('HSET', k, 'state', 'canceled', 'finished_at', ARGV[3], 'error', ARGV[6])
redis.call('HINCRBY', k, 'writes', 1)
redis.call('HDEL', k, 'request')
redis.call('PEXPIRE', k, tonumber(ARGV[4]) + 60000)
finish_accounting(ARGV[2], f[1], 'canceled', ARGV[3], 1024, tonumber(f[3] or '0'))
remove_entry(f[2])
evict(tonumber(ARGV[3]), tonumber(ARGV[4]), tonumber(ARGV[5]))
return 'done'
)lua";

/// ARGV: prefix, id.
constexpr std::string_view kForget = R"lua(
local st = redis.call('HGET', P..'job:'..ARGV[2], 'state')
if not st then return 'notfound' end
if st == 'queued' or st == 'running' then return 'conflict' end
drop_finished(ARGV[2])
return 'done'
)lua";

/// ARGV: prefix, now ms, ttl ms, bytes cap.
constexpr std::string_view kSweep = R"lua(
evict(tonumber(ARGV[2]), tonumber(ARGV[3]), tonumber(ARGV[4]))
return redis.call('GET', P..'bytes') or '0'
)lua";

std::string script(std::string_view body) {
    std::string s(kPrelude);
    s += body;
    return s;
}

std::int64_t now_ms() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

std::chrono::system_clock::time_point from_ms(std::string_view text) {
    long long ms = 0;
    std::from_chars(text.data(), text.data() + text.size(), ms);
    return std::chrono::system_clock::time_point(std::chrono::milliseconds(ms));
}

std::optional<JobState> parse_state(std::string_view s) {
    if (s == "queued") return JobState::kQueued;
    if (s == "running") return JobState::kRunning;
    if (s == "succeeded") return JobState::kSucceeded;
    if (s == "failed") return JobState::kFailed;
    if (s == "canceled") return JobState::kCanceled;
    return std::nullopt;
}

std::optional<api::Problem> problem_from_json(std::string_view text) {
    auto j = json::parse(text, nullptr, false);
    if (!j.is_object()) return std::nullopt;
    api::Problem p;
    p.status = j.value("status", 500);
    p.title = j.value("title", std::string());
    p.detail = j.value("detail", std::string());
    p.type = j.value("type", std::string("about:blank"));
    if (auto e = j.find("errors"); e != j.end() && e->is_array())
        for (const auto& fe : *e)
            p.errors.push_back({fe.value("pointer", std::string()),
                                fe.value("message", std::string())});
    return p;
}

std::string default_consumer() {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "replica");
    return std::string(host) + ":" + std::to_string(getpid());
}

bool unavailable_reply(const std::expected<RedisReply, std::string>& r) {
    return !r || r->error();
}

}  // namespace

RedisJobBackend::RedisJobBackend(const ServerConfig& config, RedisClient& redis, WorkQueue& queue,
                                 ResultCache& cache, Metrics& metrics, Admission* admission)
    : config_(config), redis_(redis), queue_(queue), cache_(cache), metrics_(metrics),
      admission_(admission),
      prefix_(config.redis_prefix),
      consumer_(config.replica_id.empty() ? default_consumer() : config.replica_id),
      rng_(std::random_device{}()) {}

RedisJobBackend::~RedisJobBackend() { stop(); }

void RedisJobBackend::start() {
    taking_ = true;
    fetcher_ = std::thread([this] { fetch_loop(); });
    housekeeper_ = std::thread([this] { housekeeping_loop(); });
}

void RedisJobBackend::stop_taking() {
    taking_ = false;
    wake_.notify_all();
}

void RedisJobBackend::stop() {
    stopping_ = true;
    taking_ = false;
    wake_.notify_all();
    if (fetcher_.joinable()) fetcher_.join();
    if (housekeeper_.joinable()) housekeeper_.join();
}

bool RedisJobBackend::ready() const { return redis_.connected(); }

std::string RedisJobBackend::not_ready_reason() const {
    return "the connection to Redis is lost; reconnecting";
}

JobBackend::Submitted RedisJobBackend::submit(JobSubmission s) {
    std::string id;
    {
        std::lock_guard lock(rng_mutex_);
        char buf[33];
        std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(rng_()),
                      static_cast<unsigned long long>(rng_()));
        id = buf;
    }
    const std::string request = s.request->dump();
    const std::string created = std::to_string(now_ms());
    const std::string png = std::to_string(s.png.compression_level);
    // A key outlives its job a little: the queue time is not known in advance.
    const std::string key_ttl =
        std::to_string((config_.job_ttl + config_.job_deadline * 4).count());
    const std::string cap = std::to_string(config_.redis_queue_bytes);
    const std::string counted = std::to_string(request.size() + kQueuedOverhead);
    // What the consumer admits: the task's estimate and its request, as admit() counts here.
    const std::string estimated =
        std::to_string(s.task ? s.task->memory_bytes() + request.size() : 0);
    const std::string body = script(kSubmit);
    auto reply = redis_.command({"EVAL", body, "0", prefix_, id, api::kind_name(s.kind), created,
                                 request, png, s.etag, s.fingerprint, s.idempotency_key, key_ttl,
                                 cap, counted, estimated});
    if (unavailable_reply(reply)) return {SubmitStatus::kUnavailable, std::nullopt};
    const std::string& verdict = reply->at(0).str;
    if (verdict == "conflict") return {SubmitStatus::kKeyConflict, std::nullopt};
    if (verdict == "overloaded") return {SubmitStatus::kOverloaded, std::nullopt};
    auto view = get(reply->at(1).str, false);
    if (!view || !*view) return {SubmitStatus::kUnavailable, std::nullopt};
    wake_.notify_all();
    return {verdict == "replayed" ? SubmitStatus::kReplayed : SubmitStatus::kCreated,
            std::move(**view)};
}

std::optional<JobView> RedisJobBackend::view_from(const std::string& id, const RedisReply& f,
                                                  bool with_result) const {
    // HMGET order: kind state progress created_at started_at finished_at error finished_by
    // [result]
    if (f.at(1).nil()) return std::nullopt;
    const auto state = parse_state(f.at(1).str);
    const auto kind = api::parse_kind(f.at(0).str);
    if (!state || !kind) return std::nullopt;
    JobView v;
    v.id = id;
    v.kind = *kind;
    v.state = *state;
    v.progress = std::strtod(f.at(2).str.c_str(), nullptr);
    v.created_at = from_ms(f.at(3).str);
    if (!f.at(4).nil()) v.started_at = from_ms(f.at(4).str);
    if (!f.at(5).nil()) v.finished_at = from_ms(f.at(5).str);
    if (!f.at(6).nil()) v.error = problem_from_json(f.at(6).str);
    v.ran_by = f.at(7).str;
    if (with_result && !f.at(8).nil()) v.result = parse_result(f.at(8).str);
    if (with_result && v.state == JobState::kSucceeded && !v.result) return std::nullopt;
    return v;
}

std::expected<std::optional<JobView>, api::Problem> RedisJobBackend::get(const std::string& id,
                                                                         bool with_result) {
    // Ids are 32 hex digits; anything else is unknown without asking Redis.
    if (id.size() != 32 || id.find_first_not_of("0123456789abcdef") != std::string::npos)
        return std::optional<JobView>{};
    const std::string k = job_key(id);
    std::vector<std::string_view> args = {"HMGET",      k,          "kind",
                                          "state",      "progress", "created_at",
                                          "started_at", "finished_at", "error",
                                          "finished_by"};
    if (with_result) args.push_back("result");
    auto reply = redis_.command(args);
    if (unavailable_reply(reply))
        return std::unexpected(backend_unavailable_problem(
            reply ? reply->str : reply.error()));
    return view_from(id, *reply, with_result);
}

JobBackend::ChangeStatus RedisJobBackend::cancel(const std::string& id,
                                                 std::optional<JobView>& view) {
    if (id.size() != 32 || id.find_first_not_of("0123456789abcdef") != std::string::npos)
        return ChangeStatus::kNotFound;
    const std::string error = api::canceled_problem().to_json().dump();
    const std::string now = std::to_string(now_ms());
    const std::string ttl = std::to_string(config_.job_ttl.count());
    const std::string cap = std::to_string(config_.job_memory);
    const std::string body = script(kCancel);
    auto reply = redis_.command({"EVAL", body, "0", prefix_, id, now, ttl, cap, error});
    if (unavailable_reply(reply)) return ChangeStatus::kUnavailable;
    auto current = get(id, false);
    if (!current) return ChangeStatus::kUnavailable;
    view = *current;
    if (reply->str == "notfound" || !view) return ChangeStatus::kNotFound;
    // This replica may run it: stop it now rather than at the next heartbeat.
    if (reply->str == "done") {
        std::lock_guard lock(mutex_);
        for (auto& [entry, running] : running_)
            if (running.id == id) running.item->control().request_cancel();
    }
    return reply->str == "conflict" ? ChangeStatus::kConflict : ChangeStatus::kDone;
}

JobBackend::ChangeStatus RedisJobBackend::forget(const std::string& id) {
    if (id.size() != 32 || id.find_first_not_of("0123456789abcdef") != std::string::npos)
        return ChangeStatus::kNotFound;
    const std::string body = script(kForget);
    auto reply = redis_.command({"EVAL", body, "0", prefix_, id});
    if (unavailable_reply(reply)) return ChangeStatus::kUnavailable;
    if (reply->str == "notfound") return ChangeStatus::kNotFound;
    if (reply->str == "conflict") return ChangeStatus::kConflict;
    return ChangeStatus::kDone;
}

void RedisJobBackend::sweep_redis() {
    const std::string body = script(kSweep);
    const std::string now = std::to_string(now_ms());
    const std::string ttl = std::to_string(config_.job_ttl.count());
    const std::string cap = std::to_string(config_.job_memory);
    (void)redis_.command({"EVAL", body, "0", prefix_, now, ttl, cap});
}

void RedisJobBackend::ensure_group() {
    auto reply = redis_.command({"XGROUP", "CREATE", key("jobs"), "workers", "0", "MKSTREAM"});
    if (!reply) return;
    if (!reply->error() || reply->str.starts_with("BUSYGROUP")) group_ready_ = true;
}

bool RedisJobBackend::take_one() {
    const std::string stream = key("jobs");
    // First the entries whose worker went silent past the visibility timeout.
    const std::string idle = std::to_string(config_.redis_visibility_timeout.count());
    auto claimed = redis_.command(
        {"XAUTOCLAIM", stream, "workers", consumer_, idle, "0-0", "COUNT", "1"});
    if (!claimed) return false;
    if (claimed->error()) {
        if (claimed->str.starts_with("NOGROUP")) group_ready_ = false;
        return false;
    }
    for (const auto& e : claimed->at(1).elements) {
        if (e.type != RedisReply::Type::kArray) continue;
        if (auto f = entry_fields(e.at(1))) return admit_entry(e.at(0).str, *f, true);
    }
    // Then new ones; the blocking read returns at once when an entry comes.
    auto fresh = redis_.command({"XREADGROUP", "GROUP", "workers", consumer_, "COUNT", "1",
                                 "BLOCK", "500", "STREAMS", stream, ">"},
                                std::chrono::milliseconds(2500));
    if (!fresh) return false;
    if (fresh->error()) {
        if (fresh->str.starts_with("NOGROUP")) group_ready_ = false;
        return false;
    }
    if (fresh->nil()) return false;
    const auto& entries = fresh->at(0).at(1);
    for (const auto& e : entries.elements) {
        if (auto f = entry_fields(e.at(1))) return admit_entry(e.at(0).str, *f, false);
        // An entry without an id: not ours to run.
        (void)redis_.command({"XACK", stream, "workers", e.at(0).str});
    }
    return false;
}

std::optional<RedisJobBackend::EntryFields> RedisJobBackend::entry_fields(const RedisReply& fields) {
    std::optional<EntryFields> out;
    std::uint64_t bytes = 0;
    for (std::size_t i = 0; i + 1 < fields.elements.size(); i += 2) {
        if (fields.at(i).str == "id") out = EntryFields{fields.at(i + 1).str, 0};
        else if (fields.at(i).str == "bytes")
            bytes = std::strtoull(fields.at(i + 1).str.c_str(), nullptr, 10);
    }
    if (out) out->bytes = bytes;
    return out;
}

bool RedisJobBackend::admit_entry(const std::string& entry, const EntryFields& f, bool reclaimed) {
    // The job's estimated memory against this replica's budget before it is taken: the run
    // holds it until the job is finished. An entry of an older version has no estimate and
    // is taken as it is.
    std::shared_ptr<Reservation> reservation;
    if (admission_ != nullptr && f.bytes > 0) {
        reservation = Reservation::try_take(*admission_, f.bytes);
        if (!reservation) {
            // It does not fit now: back to the stream's tail, for this replica once its work
            // has run or for another with room. The fetch loop waits before it reads again.
            requeued_.fetch_add(1);
            (void)redis_.command({"EVAL", script(kRequeue), "0", prefix_, f.id, entry,
                                  std::to_string(f.bytes)});
            budget_full_ = true;
            return false;
        }
    }
    if (reclaimed) reclaimed_.fetch_add(1);
    start_entry(entry, f.id, std::move(reservation));
    return true;
}

void RedisJobBackend::fetch_loop() {
    while (!stopping_) {
        {
            // Take work only for a free worker: what waits here could run on another replica.
            std::unique_lock lock(mutex_);
            wake_.wait_for(lock, std::chrono::milliseconds(100), [this] {
                return stopping_ || (taking_ && queue_.depth() == 0 &&
                                     running_.size() < static_cast<std::size_t>(config_.workers) &&
                                     queue_.running() < static_cast<std::size_t>(config_.workers));
            });
            if (stopping_) return;
            if (!taking_ || queue_.depth() != 0 ||
                running_.size() >= static_cast<std::size_t>(config_.workers) ||
                queue_.running() >= static_cast<std::size_t>(config_.workers))
                continue;
        }
        if (!group_ready_) {
            ensure_group();
            if (!group_ready_) {
                std::unique_lock lock(mutex_);
                wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return stopping_.load(); });
                continue;
            }
        }
        if (!take_one() && !redis_.connected()) {
            std::unique_lock lock(mutex_);
            wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return stopping_.load(); });
        }
        if (budget_full_.exchange(false)) {
            // A job was put back for want of memory: read again when a run here finishes (it
            // notifies) or after 100 ms (memory freed by the synchronous routes), not at once.
            std::unique_lock lock(mutex_);
            wake_.wait_for(lock, std::chrono::milliseconds(100));
        }
    }
}

void RedisJobBackend::start_entry(const std::string& entry, const std::string& id,
                                  std::shared_ptr<Reservation> reservation) {
    taken_.fetch_add(1);
    auto item = std::make_shared<WorkItem>(
        WorkItem::Clock::now() + config_.job_deadline,
        [this, entry, id, reservation = std::move(reservation)](WorkItem& self) mutable {
            run_job(entry, id, self);
            reservation.reset();  // the admitted memory goes back once the job is finished
        });
    {
        std::lock_guard lock(mutex_);
        running_[entry] = Running{id, entry, item};
    }
    if (!queue_.try_submit(item)) {
        // The queue filled meanwhile (or closes): the entry stays pending and is taken over
        // after the visibility timeout.
        std::lock_guard lock(mutex_);
        running_.erase(entry);
    }
}

void RedisJobBackend::run_job(const std::string& entry, const std::string& id, WorkItem& item) {
    auto done = [&] {
        std::lock_guard lock(mutex_);
        running_.erase(entry);
        wake_.notify_all();
    };
    const std::string now = std::to_string(now_ms());
    const std::string start_body = script(kStart);
    auto started = redis_.command({"EVAL", start_body, "0", prefix_, id, now, consumer_});
    if (unavailable_reply(started)) {
        // Redis is gone: the entry stays pending and is run again after the visibility timeout.
        return done();
    }
    const std::string& verdict = started->at(0).str;
    if (verdict != "run") {
        // Unknown (expired, deleted) or finished already (a worker died after its finish):
        // nothing to run; the entry is removed.
        (void)redis_.command({"XACK", key("jobs"), "workers", entry});
        (void)redis_.command({"XDEL", key("jobs"), entry});
        return done();
    }
    const auto kind = api::parse_kind(started->at(1).str);
    const std::string etag = started->at(4).str;
    api::PngOptions png;
    png.compression_level = std::atoi(started->at(3).str.c_str());
    const long long runs = started->at(5).integer;

    CachedOutcome result;
    if (runs > kMaxRuns) {
        api::Problem p;
        p.status = 500;
        p.title = "Internal Server Error";
        p.detail = "the job's worker stopped " + std::to_string(runs - 1) +
                   " times before it finished; it is not run again";
        result.outcome = std::unexpected(p);
    } else {
        auto body = api::parse_json_strict(started->at(2).str);
        api::Prepared task = body && kind ? config_.prepare(*kind, *body, config_.limits)
                                          : api::Prepared(std::unexpected(api::Problem{}));
        if (!task) {
            result.outcome = std::unexpected(task.error());
        } else {
            result = run_cached(**task, item, png, etag, cache_keys(*kind, *body, png), &cache_,
                                config_.limits);
        }
    }
    // A cancel (from any replica) made the job canceled already; the finish below is refused.
    std::string state, result_text, error_text;
    std::uint64_t size = kJobOverhead;
    if (result.outcome) {
        state = "succeeded";
        result_text = serialize_result(**result.outcome);
        size += (*result.outcome)->body.size();
        if (kind) metrics_.observe_work(std::string(api::kind_name(*kind)), (*result.outcome)->pixels);
    } else {
        state = result.outcome.error().status == 409 ? "canceled" : "failed";
        error_text = result.outcome.error().to_json().dump();
    }
    const std::string finish_body = script(kFinish);
    const std::string finished = std::to_string(now_ms());
    const std::string ttl = std::to_string(config_.job_ttl.count());
    const std::string cap = std::to_string(config_.job_memory);
    const std::string counted = std::to_string(size);
    // The finish must reach Redis: retried while Redis is away, up to the visibility timeout
    // (then the entry stays pending and another replica runs the job again; the worker is not
    // held longer). A Redis error other than LOADING is not retried.
    const auto give_up = WorkItem::Clock::now() + config_.redis_visibility_timeout;
    for (;;) {
        auto reply = redis_.command({"EVAL", finish_body, "0", prefix_, id, state, finished, ttl,
                                     cap, result_text, error_text, counted, consumer_});
        if (reply && reply->error() && !reply->str.starts_with("LOADING")) {
            std::fprintf(stderr, "shadelab: finishing job %s: %s\n", id.c_str(),
                         reply->str.c_str());
            break;
        }
        if (!unavailable_reply(reply)) {
            if (reply->integer == 1) finished_here_.fetch_add(1);
            else {
                duplicate_finishes_.fetch_add(1);
                (void)redis_.command({"XACK", key("jobs"), "workers", entry});
                (void)redis_.command({"XDEL", key("jobs"), entry});
            }
            break;
        }
        if (stopping_ || WorkItem::Clock::now() > give_up) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    done();
}

void RedisJobBackend::heartbeat() {
    std::vector<Running> running;
    {
        std::lock_guard lock(mutex_);
        for (const auto& [entry, r] : running_) running.push_back(r);
    }
    const std::string stream = key("jobs");
    for (const auto& r : running) {
        // Progress for any replica's status, the state for a cancel from elsewhere, and the
        // entry's idle time back to zero (XCLAIM to ourselves) so that no one takes it over.
        const std::string progress = std::to_string(r.item->control().progress());
        const std::string k = job_key(r.id);
        auto state = redis_.command({"HGET", k, "state"});
        if (!state || state->error()) return;
        if (state->str == "running") {
            (void)redis_.command({"HSET", k, "progress", progress});
        } else if (state->str != "queued") {
            // Canceled (or finished by another replica, or gone): the run's output would be
            // dropped by the finish script anyway. ("queued": not started yet.)
            r.item->control().request_cancel();
        }
        (void)redis_.command({"XCLAIM", stream, "workers", consumer_, "0", r.entry, "JUSTID"});
    }
}

void RedisJobBackend::housekeeping_loop() {
    auto next_sweep = std::chrono::steady_clock::now();
    while (!stopping_) {
        {
            std::unique_lock lock(mutex_);
            wake_.wait_for(lock, kHeartbeat, [this] { return stopping_.load(); });
            if (stopping_) return;
        }
        // PING keeps the connection state (readiness) current and drives the reconnects.
        (void)redis_.command({"PING"});
        if (!redis_.connected()) continue;
        heartbeat();
        if (std::chrono::steady_clock::now() >= next_sweep) {
            sweep_redis();
            next_sweep = std::chrono::steady_clock::now() + std::chrono::seconds(1);
        }
    }
}

std::string RedisJobBackend::metrics_text() {
    std::string t;
    t += gauge_text("shadelab_redis_up", "1 while this replica reaches Redis.",
                    redis_.connected() ? 1.0 : 0.0);
    t += counter_text("shadelab_redis_reconnects_total",
                      "Connections to Redis made again after a loss.", "",
                      {{"", redis_.reconnects()}});
    t += counter_text(
        "shadelab_redis_jobs_taken_total",
        "Jobs this replica took from the stream, and of them those taken over "
        "from a silent replica.",
        "how", {{"new", taken_.load() - reclaimed_.load()}, {"reclaimed", reclaimed_.load()}});
    t += counter_text("shadelab_redis_jobs_requeued_total",
                      "Jobs this replica read from the stream but put back at its tail: their "
                      "estimated memory did not fit its budget then.",
                      "", {{"", requeued_.load()}});
    t += counter_text("shadelab_redis_jobs_finished_total",
                      "Results this replica wrote, and runs whose job was finished already (a "
                      "cancel, or a job run twice: its result was not written again).",
                      "written",
                      {{"true", finished_here_.load()}, {"false", duplicate_finishes_.load()}});
    // Fleet-wide figures from Redis (absent while it cannot be reached).
    auto counts = redis_.command({"HGETALL", key("counts")});
    auto bytes = redis_.command({"GET", key("bytes")});
    if (counts && !counts->error() && bytes && !bytes->error()) {
        std::array<std::size_t, 5> by_state{};
        for (std::size_t i = 0; i + 1 < counts->elements.size(); i += 2)
            if (auto s = parse_state(counts->at(i).str))
                by_state[static_cast<std::size_t>(*s)] = static_cast<std::size_t>(
                    std::max(0LL, std::atoll(counts->at(i + 1).str.c_str())));
        t += gauge_text("shadelab_job_result_bytes", "Bytes of finished jobs kept (all replicas).",
                        std::strtod(bytes->str.c_str(), nullptr));
        t += jobs_by_state_text(by_state);
    }
    return t;
}

}  // namespace shadelab::server
