#pragma once
/// \file
/// Where core runs its parallel loops: an executor that runs the items of a loop on a fixed set
/// of worker threads (pbrt-v4's ParallelFor over one pool). Code that wants parallelism takes an
/// Executor& and never starts threads of its own, so one pool made by the program bounds the
/// compute threads of every operation running at once.

#include <cstddef>
#include <memory>
#include <type_traits>
#include <utility>

namespace shadelab::core {

/// A non-owning reference to a callable `void(std::size_t item, std::size_t worker)`. The
/// callable must outlive every call through the reference.
class ItemFunction {
public:
    template <class F>
        requires(!std::is_same_v<std::remove_cvref_t<F>, ItemFunction>)
    ItemFunction(F& f) noexcept  // NOLINT(google-explicit-constructor): a view, like std::span
        : object_(const_cast<void*>(static_cast<const void*>(std::addressof(f)))),
          call_([](void* o, std::size_t item, std::size_t worker) {
              (*static_cast<F*>(o))(item, worker);
          }) {}
    void operator()(std::size_t item, std::size_t worker) const { call_(object_, item, worker); }

private:
    void* object_;
    void (*call_)(void*, std::size_t, std::size_t);
};

/// Runs the items of a loop on its workers. Thread-safe: several threads may run loops at once
/// (they share the workers).
class Executor {
public:
    virtual ~Executor() = default;

    /// How many items may run at once (>= 1): the size of a per-worker arena, indexed by the
    /// `worker` argument of the loop's function.
    [[nodiscard]] virtual std::size_t workers() const noexcept = 0;

    /// Calls fn(item, worker) once for each item in [0, count), in no fixed order and possibly at
    /// the same time, and returns when every call has returned. `worker` < workers() names the
    /// thread running the call: two calls running at the same time never get the same worker, so
    /// fn may use scratch memory indexed by it. fn must not throw. Calls from inside an item of
    /// the same executor are allowed (the calling worker helps).
    virtual void parallel_for(std::size_t count, ItemFunction fn) = 0;
};

/// An executor of one worker: the calling thread runs every item, in order. For single-threaded
/// callers (a command-line tool, a test) that need no pool.
class InlineExecutor final : public Executor {
public:
    [[nodiscard]] std::size_t workers() const noexcept override { return 1; }
    void parallel_for(std::size_t count, ItemFunction fn) override {
        for (std::size_t i = 0; i < count; ++i) fn(i, 0);
    }
};

}  // namespace shadelab::core
