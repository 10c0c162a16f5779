#include "server/thread_roles.h"

#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>

namespace shadelab::server {

namespace {

const char* role_name(ThreadRole role) {
    switch (role) {
        case ThreadRole::kIo: return "io";
        case ThreadRole::kWorker: return "worker";
        case ThreadRole::kCompute: return "compute";
        case ThreadRole::kWatchdog: return "watchdog";
    }
    return "thread";
}

}  // namespace

void enter_thread_role(ThreadRole role, std::size_t index) {
    if (role == ThreadRole::kWorker || role == ThreadRole::kCompute) {
        // On Linux setpriority(PRIO_PROCESS, tid) sets one thread's nice value (threads are
        // tasks of their own; POSIX would have it per process). Lowering needs no privilege.
        const int nice = std::min(19, this_thread_nice() + kBackgroundNice);
        setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), nice);
    }
    // The name last: a thread seen by its role's name (ps, /proc) already runs at its priority.
    // Names are at most 15 characters (the kernel's comm).
    char name[16];
    if (role == ThreadRole::kWatchdog)
        std::snprintf(name, sizeof name, "sl-%s", role_name(role));
    else
        std::snprintf(name, sizeof name, "sl-%s-%zu", role_name(role), index);
    pthread_setname_np(pthread_self(), name);
}

int this_thread_nice() {
    errno = 0;
    const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
    return errno == 0 ? nice : 0;
}

}  // namespace shadelab::server
