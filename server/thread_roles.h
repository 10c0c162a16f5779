#pragma once
/// \file
/// The threads of `shadelab serve` by role, named for `ps -L`, `top -H` and `perf`, and the
/// priority of each. The I/O threads read, validate and answer every request (GET /healthz,
/// POST /v1/jobs, the 503 of a full budget) in microseconds, but wait for a core like any other
/// thread: while two workers and the compute pool render on every core, a woken I/O thread
/// waited up to 11 ms for one (`perf sched timehist`, a burst of maximal renders on 2 cores).
/// Worker and compute threads therefore run at a lower priority (nice +kBackgroundNice over
/// the process's): they still get every core no one else wants, but a woken I/O thread, or the
/// client on the same machine, is run first.

#include <cstddef>

namespace shadelab::server {

/// How much lower (in nice steps) worker and compute threads run than the rest of the process.
/// At +10 a thread weighs about a tenth of a default one (Linux: 110 against 1024).
inline constexpr int kBackgroundNice = 10;

enum class ThreadRole {
    kIo,        ///< an event loop: sessions, routing, validation, answers
    kWorker,    ///< a worker of the work queue: runs one admitted item at a time
    kCompute,   ///< a thread of the pool the renders' parallel loops share
    kWatchdog,  ///< the work queue's deadline watchdog
};

/// Names the calling thread "sl-<role>-<index>" and, for workers and compute threads, lowers
/// its priority by kBackgroundNice. Best effort: a failure (a sandbox refusing setpriority)
/// changes nothing else.
void enter_thread_role(ThreadRole role, std::size_t index);

/// The nice value of the calling thread (Linux: per thread), for tests.
[[nodiscard]] int this_thread_nice();

}  // namespace shadelab::server
