// The session's one timer, as decisions driven with explicit times (no clock, no sleep): which
// deadline applies in each phase, when the real timer is moved, and when a wake-up closes the
// phase. The expected times are the contract's (server/README.md, "Request path"): the header
// deadline counts from its first byte, the body's from the end of the header, the idle timeout
// from the end of the last answer.
#include "server/session_timer.h"

#include <optional>
#include <vector>

#include <gtest/gtest.h>

namespace shadelab::server {
namespace {

using Phase = SessionTimer::Phase;
using std::chrono::milliseconds;

const SessionTimer::TimePoint t0{};  // an arbitrary origin
SessionTimer::TimePoint at(int ms) { return t0 + milliseconds(ms); }

SessionTimer::Timeouts timeouts(int header = 300, int body = 300, int idle = 2000,
                                int write = 2000, int linger = 1000) {
    return {milliseconds(idle), milliseconds(header), milliseconds(body), milliseconds(write),
            milliseconds(linger)};
}

// The real timer as asio runs it: one pending wait; moving it completes the old wait as aborted
// (delivered after the new one is started, as asio posts it); a wait completes at its time.
class Harness {
public:
    explicit Harness(SessionTimer::Timeouts t) : timer(t) {}

    void begin(Phase phase, int now_ms) {
        const auto wait = timer.begin(phase, at(now_ms));
        if (!wait) return;
        const std::optional<SessionTimer::Wait> old = pending;
        pending = wait;
        ++moves;
        if (old) {
            const auto wake = timer.on_wake(old->generation, true, at(now_ms));
            EXPECT_FALSE(wake.expire);
            EXPECT_FALSE(wake.wait_again);
        }
    }
    /// Lets the timer run until `until_ms`: every wait due by then completes at its time.
    void run_until(int until_ms) {
        while (pending && pending->at <= at(until_ms)) {
            const auto wait = *pending;
            pending.reset();
            ++wakes;
            const auto wake = timer.on_wake(wait.generation, false, wait.at);
            if (wake.wait_again) pending = wake.wait_again;
            if (wake.expire) expired_at.push_back(wait.at);
        }
    }

    SessionTimer timer;
    std::optional<SessionTimer::Wait> pending;
    std::vector<SessionTimer::TimePoint> expired_at;
    int moves = 0;
    int wakes = 0;
};

TEST(SessionTimer, EachPhaseHasItsConfiguredTimeout) {
    const SessionTimer timer(timeouts(1, 2, 3, 4, 5));
    EXPECT_EQ(timer.timeout(Phase::kHeader), milliseconds(1));
    EXPECT_EQ(timer.timeout(Phase::kBody), milliseconds(2));
    EXPECT_EQ(timer.timeout(Phase::kIdle), milliseconds(3));
    EXPECT_EQ(timer.timeout(Phase::kWrite), milliseconds(4));
    EXPECT_EQ(timer.timeout(Phase::kLinger), milliseconds(5));
}

// A header trickling in a byte every 50 ms: each read would reset a per-read timer; the header
// deadline stays 300 ms after its first byte (the session begins the phase once per request).
TEST(SessionTimer, TricklingHeaderIsCutAtTheDeadlineFromItsFirstByte) {
    Harness h(timeouts(/*header=*/300));
    h.begin(Phase::kIdle, 0);  // idle wait: the timer waits until 2000
    h.begin(Phase::kHeader, 10);  // first byte at 10: an earlier deadline moves the timer
    EXPECT_EQ(h.timer.deadline(), at(310));
    EXPECT_EQ(h.timer.waiting_until(), at(310));
    for (int byte_at = 60; byte_at < 310; byte_at += 50) {
        h.run_until(byte_at);  // a byte arrives; nothing is told to the timer
        EXPECT_TRUE(h.expired_at.empty()) << byte_at;
        EXPECT_EQ(h.timer.phase(), Phase::kHeader);
    }
    h.run_until(309);
    EXPECT_FALSE(h.timer.expired());
    h.run_until(310);
    ASSERT_EQ(h.expired_at.size(), 1u);
    EXPECT_EQ(h.expired_at[0], at(310));  // not 300 ms after the last byte (560)
    EXPECT_TRUE(h.timer.expired());
    EXPECT_EQ(h.timer.phase(), std::nullopt);
    EXPECT_EQ(h.moves, 2);
}

// The bug this guards against: after a request (header phase, 100 ms) the timer still waits for
// the old header deadline; when it wakes there, during the idle wait, it must wait on for the
// idle timeout counted from the end of the answer instead of closing the connection.
TEST(SessionTimer, IdleTimeoutCountsFromTheLastAnswerNotFromAnEarlierPhase) {
    Harness h(timeouts(/*header=*/100, /*body=*/300, /*idle=*/1200, /*write=*/2000));
    h.begin(Phase::kIdle, 0);
    h.begin(Phase::kHeader, 5);  // deadline 105: the timer is moved there
    h.timer.end();  // header read at 8, no body
    h.begin(Phase::kWrite, 9);  // 2009: later than 105, the timer is not moved
    h.timer.end();  // written at 12
    h.begin(Phase::kIdle, 12);  // 1212: not moved either
    EXPECT_EQ(h.timer.deadline(), at(1212));
    EXPECT_EQ(h.timer.waiting_until(), at(105));
    EXPECT_EQ(h.moves, 2);  // nothing moved after the header began
    h.run_until(1211);
    EXPECT_TRUE(h.expired_at.empty());  // woke at 105, waits again
    EXPECT_EQ(h.wakes, 1);
    EXPECT_EQ(h.timer.waiting_until(), at(1212));
    h.run_until(1212);
    ASSERT_EQ(h.expired_at.size(), 1u);
    EXPECT_EQ(h.expired_at[0], at(1212));
}

// Keep-alive traffic: many requests, each header phase later than the last; the close comes
// one idle timeout after the last answer, and the timer is not moved once per request.
TEST(SessionTimer, KeepAliveRequestsMoveTheTimerOnlyForAnEarlierDeadline) {
    Harness h(timeouts(/*header=*/100, /*body=*/300, /*idle=*/1200, /*write=*/2000));
    h.begin(Phase::kIdle, 0);
    for (int i = 0; i < 10; ++i) {
        const int t = 1 + 50 * i;
        h.run_until(t);
        h.begin(Phase::kHeader, t);
        h.timer.end();
        h.begin(Phase::kWrite, t + 1);
        h.timer.end();
        h.begin(Phase::kIdle, t + 2);
    }
    EXPECT_TRUE(h.expired_at.empty());
    h.run_until(10'000);
    ASSERT_EQ(h.expired_at.size(), 1u);
    EXPECT_EQ(h.expired_at[0], at(1 + 50 * 9 + 2 + 1200));
    // Moved by the first idle wait (2000) and the first header (101); then only when it woke
    // and waited again for the idle deadline, so that the next header's deadline was earlier:
    // requests 3, 5, 7 and 9 (at 101, 201, 301, 401). Six moves for ten requests.
    EXPECT_EQ(h.moves, 6);
}

TEST(SessionTimer, BodyTimeoutCountsFromTheEndOfTheHeader) {
    Harness h(timeouts(/*header=*/300, /*body=*/300));
    h.begin(Phase::kIdle, 0);
    h.begin(Phase::kHeader, 0);
    h.timer.end();
    h.begin(Phase::kBody, 250);  // deadline 550, later than the timer's 300
    h.run_until(300);
    EXPECT_TRUE(h.expired_at.empty());  // the header deadline has no say over the body
    EXPECT_EQ(h.timer.waiting_until(), at(550));
    h.run_until(549);
    EXPECT_FALSE(h.timer.expired());
    h.run_until(550);
    ASSERT_EQ(h.expired_at.size(), 1u);
    EXPECT_EQ(h.expired_at[0], at(550));
}

TEST(SessionTimer, AShortWriteTimeoutMovesTheTimerEarlier) {
    Harness h(timeouts(/*header=*/300, /*body=*/300, /*idle=*/2000, /*write=*/50));
    h.begin(Phase::kIdle, 0);  // 2000
    h.begin(Phase::kHeader, 10);  // 310
    h.timer.end();
    h.begin(Phase::kWrite, 20);  // 70: earlier, moved
    EXPECT_EQ(h.timer.waiting_until(), at(70));
    EXPECT_EQ(h.moves, 3);
    h.run_until(70);
    ASSERT_EQ(h.expired_at.size(), 1u);
    EXPECT_EQ(h.expired_at[0], at(70));
}

TEST(SessionTimer, AnEndedPhaseNeverExpiresAndTheNextPhaseWaitsAnew) {
    Harness h(timeouts());
    h.begin(Phase::kHeader, 0);
    h.timer.end();
    h.run_until(5000);
    EXPECT_TRUE(h.expired_at.empty());
    EXPECT_EQ(h.timer.waiting_until(), std::nullopt);  // the wake found no phase
    h.begin(Phase::kLinger, 5000);  // nothing pending: a new wait, 1000 ms
    EXPECT_EQ(h.timer.waiting_until(), at(6000));
    h.run_until(6000);
    ASSERT_EQ(h.expired_at.size(), 1u);
    EXPECT_EQ(h.expired_at[0], at(6000));
}

TEST(SessionTimer, ASupersededWaitThatCompletesAnywayDoesNothing) {
    // asio cannot abort a wait whose completion is already queued: it then completes with
    // success after the timer was moved; only the latest wait acts.
    SessionTimer timer(timeouts());
    const auto first = timer.begin(Phase::kIdle, at(0));  // 2000
    ASSERT_TRUE(first);
    const auto second = timer.begin(Phase::kHeader, at(1));  // 301: moved
    ASSERT_TRUE(second);
    EXPECT_NE(first->generation, second->generation);
    const auto stale = timer.on_wake(first->generation, false, at(2000));
    EXPECT_FALSE(stale.expire);
    EXPECT_FALSE(stale.wait_again);
    EXPECT_FALSE(timer.expired());
    EXPECT_EQ(timer.waiting_until(), at(301));
    const auto due = timer.on_wake(second->generation, false, at(301));
    EXPECT_TRUE(due.expire);
    EXPECT_TRUE(timer.expired());
}

TEST(SessionTimer, AnEarlyOrLateWakeIsJudgedByTheTimeItCame) {
    SessionTimer timer(timeouts());
    const auto wait = timer.begin(Phase::kBody, at(0));  // 300
    ASSERT_TRUE(wait);
    // Woken before the deadline: wait again, for the same deadline.
    const auto early = timer.on_wake(wait->generation, false, at(299));
    EXPECT_FALSE(early.expire);
    ASSERT_TRUE(early.wait_again);
    EXPECT_EQ(early.wait_again->at, at(300));
    // Late (a busy loop): expired all the same.
    const auto late = timer.on_wake(early.wait_again->generation, false, at(900));
    EXPECT_TRUE(late.expire);
    // A new phase clears it.
    EXPECT_TRUE(timer.expired());
    (void)timer.begin(Phase::kIdle, at(900));
    EXPECT_FALSE(timer.expired());
    EXPECT_EQ(timer.deadline(), at(2900));
}

TEST(SessionTimer, AnAbortedWaitOfTheLatestGenerationDoesNothing) {
    // The session is going away (its timer destroyed): no expiry, no new wait.
    SessionTimer timer(timeouts());
    const auto wait = timer.begin(Phase::kWrite, at(0));
    ASSERT_TRUE(wait);
    const auto wake = timer.on_wake(wait->generation, true, at(5000));
    EXPECT_FALSE(wake.expire);
    EXPECT_FALSE(wake.wait_again);
    EXPECT_EQ(timer.waiting_until(), std::nullopt);
}

}  // namespace
}  // namespace shadelab::server
