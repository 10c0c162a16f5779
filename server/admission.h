#pragma once
/// \file
/// Admission of work by its memory cost. Before work is queued its cost in bytes is estimated
/// (api::Task::memory_bytes: inputs, working buffers, output) and taken from a budget; it is
/// given back when the work item is gone (run, canceled or dropped). Work that does not fit is
/// refused at once (503 + Retry-After), so nothing waits behind work that cannot run.
///
/// `Admission` is the narrow interface a job backend needs ("admit N bytes", "give N bytes
/// back"); MemoryBudget is the in-process one. A backend that keeps results elsewhere (Redis)
/// passes no `retained` callback; the embedded job store passes the bytes of the results it
/// keeps, so that retained results count against the same budget.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>

namespace shadelab::server {

class Admission {
public:
    virtual ~Admission() = default;
    /// Takes `bytes` if they fit in what is left; all or nothing, never blocks.
    [[nodiscard]] virtual bool try_acquire(std::uint64_t bytes) = 0;
    /// Gives back bytes an earlier try_acquire() took.
    virtual void release(std::uint64_t bytes) noexcept = 0;
    /// Bytes held now (admitted work and retained results).
    [[nodiscard]] virtual std::uint64_t used() const = 0;
    /// The budget in bytes.
    [[nodiscard]] virtual std::uint64_t capacity() const noexcept = 0;
};

/// A budget of `capacity` bytes. Thread-safe (one atomic; the retained callback may lock).
class MemoryBudget final : public Admission {
public:
    /// `retained`, when given, returns bytes held outside admitted work (kept job results).
    explicit MemoryBudget(std::uint64_t capacity, std::function<std::uint64_t()> retained = {})
        : capacity_(capacity), retained_(std::move(retained)) {}

    [[nodiscard]] bool try_acquire(std::uint64_t bytes) override;
    void release(std::uint64_t bytes) noexcept override;
    [[nodiscard]] std::uint64_t used() const override;
    [[nodiscard]] std::uint64_t capacity() const noexcept override { return capacity_; }
    /// Bytes of admitted work only (without retained results).
    [[nodiscard]] std::uint64_t admitted() const noexcept { return admitted_.load(); }

private:
    const std::uint64_t capacity_;
    std::function<std::uint64_t()> retained_;
    std::atomic<std::uint64_t> admitted_{0};
};

/// Bytes taken from an Admission, given back when the last copy of the holder is destroyed.
class Reservation {
public:
    Reservation(Admission& admission, std::uint64_t bytes) : admission_(&admission), bytes_(bytes) {}
    Reservation(const Reservation&) = delete;
    Reservation& operator=(const Reservation&) = delete;
    ~Reservation() { admission_->release(bytes_); }
    [[nodiscard]] std::uint64_t bytes() const noexcept { return bytes_; }

    /// A shared reservation of `bytes`, or null when they do not fit.
    static std::shared_ptr<Reservation> try_take(Admission& admission, std::uint64_t bytes) {
        if (!admission.try_acquire(bytes)) return nullptr;
        return std::make_shared<Reservation>(admission, bytes);
    }

private:
    Admission* admission_;
    std::uint64_t bytes_;
};

}  // namespace shadelab::server
