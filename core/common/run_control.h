#pragma once
/// \file
/// Cooperative cancellation and progress reporting between a long-running core operation
/// (a render, a fill) and whoever runs it (the job queue, the CLI), and where the runner wants
/// it to run: its executor and its choice of loops. Thread-safe.

#include <atomic>

#include "core/common/simd.h"

namespace shadelab::core {

class Executor;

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

    /// The runner's executor for the operation's parallel loops (not owned; it outlives the
    /// run), or null: the operation picks (a render starts a pool of its own). Set before run.
    void set_executor(Executor* executor) noexcept { executor_ = executor; }
    [[nodiscard]] Executor* executor() const noexcept { return executor_; }
    /// The runner's choice of loops (kAuto unless set). Set before run.
    void set_simd(Simd simd) noexcept { simd_ = simd; }
    [[nodiscard]] Simd simd() const noexcept { return simd_; }

private:
    Executor* executor_ = nullptr;
    Simd simd_ = Simd::kAuto;
    std::atomic<bool> cancel_{false};
    std::atomic<double> progress_{0.0};
};

}  // namespace shadelab::core
