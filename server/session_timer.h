#pragma once
/// \file
/// The decisions behind an HTTP session's one timer, without the timer: which deadline applies
/// now, when the real timer must be moved, and whether a wake-up means "time is up". No clock is
/// read here: every call takes the time point it is about, so tests drive it with explicit times.
///
/// A session runs in phases (idle wait, header, body, write, lingering close); each phase's
/// deadline is counted from the start of that phase, once: the reads within a phase (a header
/// that trickles in byte by byte) do not move it. The real timer is moved only when a phase needs
/// an earlier deadline than the one it already waits for (in steady keep-alive traffic no timer
/// is touched per request); a wake-up before the current phase's deadline (the timer was set for
/// an earlier phase) waits again, for the current deadline.

#include <chrono>
#include <cstdint>
#include <optional>

namespace shadelab::server {

class SessionTimer {
public:
    using Clock = std::chrono::steady_clock;
    using TimePoint = Clock::time_point;
    using Duration = std::chrono::milliseconds;

    enum class Phase {
        kIdle,    ///< keep-alive: waiting for the first bytes of a next request
        kHeader,  ///< the request line and headers, from their first byte
        kBody,    ///< the body, after the header
        kWrite,   ///< one answer (or a 100 Continue) to the client
        kLinger,  ///< lingering close: reading and dropping what the client still sends
    };

    struct Timeouts {
        Duration idle;
        Duration header;
        Duration body;
        Duration write;
        Duration linger;
    };

    /// One wait of the real timer: until `at`; its completion is reported with `generation`.
    struct Wait {
        TimePoint at;
        std::uint64_t generation;
    };

    /// What a completed wait asks of the session.
    struct WakeUp {
        /// The phase ran out of time: cancel its pending operation (expired() is now true).
        bool expire = false;
        /// Wait again (the timer woke for an earlier phase's deadline).
        std::optional<Wait> wait_again;
    };

    explicit SessionTimer(Timeouts timeouts) noexcept : timeouts_(timeouts) {}

    [[nodiscard]] Duration timeout(Phase phase) const noexcept;

    /// Starts `phase` at `now`: its deadline is now + its timeout, expired() turns false. Returns
    /// the wait to start (moving the real timer, which aborts the pending wait), or nothing when
    /// the pending wait wakes no later than the deadline (it waits again then).
    [[nodiscard]] std::optional<Wait> begin(Phase phase, TimePoint now) noexcept;
    /// Ends the phase (its operation completed): a pending wait then does nothing when it wakes.
    void end() noexcept { phase_.reset(); }
    /// The wait of `generation` completed at `now`; `aborted` when it was canceled (the timer
    /// was moved or destroyed). Waits superseded by a later one, and waits with no phase left to
    /// time, ask nothing.
    [[nodiscard]] WakeUp on_wake(std::uint64_t generation, bool aborted, TimePoint now) noexcept;

    /// The phase being timed, if any.
    [[nodiscard]] std::optional<Phase> phase() const noexcept { return phase_; }
    /// The deadline of the phase being timed (or of the last one).
    [[nodiscard]] TimePoint deadline() const noexcept { return deadline_; }
    /// The last phase begun ran out of time (until the next begin()).
    [[nodiscard]] bool expired() const noexcept { return expired_; }
    /// When the real timer wakes, if a wait is pending.
    [[nodiscard]] std::optional<TimePoint> waiting_until() const noexcept {
        return waiting_ ? std::optional<TimePoint>(wait_at_) : std::nullopt;
    }

private:
    Wait start_wait(TimePoint at) noexcept;

    Timeouts timeouts_;
    std::optional<Phase> phase_;
    TimePoint deadline_{};
    bool expired_ = false;
    bool waiting_ = false;  ///< a wait of the real timer is pending
    TimePoint wait_at_{};
    std::uint64_t generation_ = 0;  ///< only the latest wait acts
};

}  // namespace shadelab::server
