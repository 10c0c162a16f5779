// The threads of a running server by role: every one named, workers and compute threads at a
// lower priority than the I/O threads (so that a woken I/O thread is run before a render), the
// I/O threads and the watchdog at the process's own. Read from /proc (the kernel's view), not
// from the code that set them.
#include "server/thread_roles.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

/// Name -> nice value of every thread of this process, from /proc/self/task/*/{comm,stat}.
std::multimap<std::string, int> threads_by_name() {
    std::multimap<std::string, int> out;
    for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
        std::string name, stat;
        std::getline(std::ifstream(task.path() / "comm"), name);
        std::getline(std::ifstream(task.path() / "stat"), stat);
        // Fields after the ")" that closes the name: state is field 3, nice field 19.
        std::istringstream rest(stat.substr(stat.rfind(')') + 2));
        std::string field;
        for (int i = 3; i < 19; ++i) rest >> field;
        int nice = 0;
        rest >> nice;
        out.emplace(name, nice);
    }
    return out;
}

int process_nice() {
    // The main thread's nice (the thread group leader's stat).
    std::string stat;
    std::getline(std::ifstream("/proc/self/stat"), stat);
    std::istringstream rest(stat.substr(stat.rfind(')') + 2));
    std::string field;
    for (int i = 3; i < 19; ++i) rest >> field;
    int nice = 0;
    rest >> nice;
    return nice;
}

TEST(ThreadRoles, WorkersAndComputeThreadsRunBelowTheIoThreads) {
    const int base = process_nice();
    const int background = std::min(19, base + kBackgroundNice);
    if (background == base) GTEST_SKIP() << "the test process runs at nice 19: nothing lower";
    ServerConfig config = testing::test_config();
    config.io_threads = 2;
    config.workers = 2;
    config.compute_threads = 3;
    testing::RunningServer server(config);
    // Each thread takes its role (priority, then name) as its first step, which may come after
    // start() returns: wait until every one is named (bounded, no sleep); the checks below then
    // read the priorities of that moment.
    std::multimap<std::string, int> threads;
    EXPECT_TRUE(testing::eventually([&] {
        threads = threads_by_name();
        for (const char* name : {"sl-io-0", "sl-io-1", "sl-watchdog", "sl-worker-0",
                                 "sl-worker-1", "sl-compute-0", "sl-compute-1", "sl-compute-2"})
            if (threads.count(name) == 0) return false;
        return true;
    }));
    auto nice_of = [&](const std::string& name) {
        EXPECT_EQ(threads.count(name), 1u) << name;
        auto it = threads.find(name);
        return it == threads.end() ? -100 : it->second;
    };
    EXPECT_EQ(nice_of("sl-io-0"), base);
    EXPECT_EQ(nice_of("sl-io-1"), base);
    EXPECT_EQ(nice_of("sl-watchdog"), base);
    EXPECT_EQ(nice_of("sl-worker-0"), background);
    EXPECT_EQ(nice_of("sl-worker-1"), background);
    EXPECT_EQ(threads.count("sl-worker-2"), 0u);
    for (const char* name : {"sl-compute-0", "sl-compute-1", "sl-compute-2"})
        EXPECT_EQ(nice_of(name), background);
    EXPECT_EQ(threads.count("sl-compute-3"), 0u);
}

}  // namespace
}  // namespace shadelab::server
