#include "server/session_timer.h"

namespace shadelab::server {

SessionTimer::Duration SessionTimer::timeout(Phase phase) const noexcept {
    switch (phase) {
        case Phase::kIdle: return timeouts_.idle;
        case Phase::kHeader: return timeouts_.header;
        case Phase::kBody: return timeouts_.body;
        case Phase::kWrite: return timeouts_.write;
        case Phase::kLinger: return timeouts_.linger;
    }
    return timeouts_.idle;
}

std::optional<SessionTimer::Wait> SessionTimer::begin(Phase phase, TimePoint now) noexcept {
    phase_ = phase;
    expired_ = false;
    deadline_ = now + timeout(phase);
    if (waiting_ && wait_at_ <= deadline_) return std::nullopt;
    return start_wait(deadline_);
}

SessionTimer::Wait SessionTimer::start_wait(TimePoint at) noexcept {
    waiting_ = true;
    wait_at_ = at;
    return Wait{at, ++generation_};
}

SessionTimer::WakeUp SessionTimer::on_wake(std::uint64_t generation, bool aborted,
                                           TimePoint now) noexcept {
    if (generation != generation_) return {};  // superseded by a later wait
    waiting_ = false;
    if (aborted || !phase_) return {};
    if (now < deadline_) return WakeUp{false, start_wait(deadline_)};
    expired_ = true;
    phase_.reset();
    return WakeUp{true, std::nullopt};
}

}  // namespace shadelab::server
