#pragma once
/// \file
/// Cooperative cancellation and progress reporting between a long-running core operation
/// (a render, a fill) and whoever runs it (the job queue, the CLI). Thread-safe.

#include <atomic>

namespace shadelab::core {

/// Shared between the runner and the running operation. The operation polls `canceled()` at
/// coarse intervals (per band, per few thousand pixels) and reports `set_progress(f)`,
/// f in [0, 1], monotonically non-decreasing.
class RunControl {
public:
    /// Asks the operation to stop as soon as it next polls.
    void request_cancel() noexcept { cancel_.store(true, std::memory_order_relaxed); }
    /// True once request_cancel() was called.
    [[nodiscard]] bool canceled() const noexcept { return cancel_.load(std::memory_order_relaxed); }
    /// Fraction done, 0..1.
    void set_progress(double fraction) noexcept {
        progress_.store(fraction, std::memory_order_relaxed);
    }
    [[nodiscard]] double progress() const noexcept {
        return progress_.load(std::memory_order_relaxed);
    }

private:
    std::atomic<bool> cancel_{false};
    std::atomic<double> progress_{0.0};
};

}  // namespace shadelab::core
