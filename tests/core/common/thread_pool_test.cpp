#include "core/common/thread_pool.h"

#include <atomic>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/executor.h"
#include "core/geometry/primitives.h"
#include "core/render/render_arena.h"
#include "core/render/renderer.h"

namespace shadelab::core {
namespace {

/// Threads of this process now (the kernel's count in /proc/self/status).
int process_threads() {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
        if (key == "Threads:") {
            int n = 0;
            status >> n;
            return n;
        }
        std::getline(status, key);
    }
    return -1;
}

TEST(ThreadPool, RunsEveryItemOnceOnDistinctWorkers) {
    ThreadPool pool(3);
    ASSERT_EQ(pool.workers(), 3u);
    std::vector<std::atomic<int>> runs(1000);
    std::atomic<bool> busy[3] = {false, false, false};
    std::atomic<bool> shared_worker{false};
    auto item = [&](std::size_t i, std::size_t worker) {
        ASSERT_LT(worker, 3u);
        if (busy[worker].exchange(true)) shared_worker = true;
        ++runs[i];
        busy[worker] = false;
    };
    pool.parallel_for(runs.size(), item);
    for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
    EXPECT_FALSE(shared_worker.load());
    pool.parallel_for(0, item);  // nothing to do: returns
}

TEST(ThreadPool, OnStartRunsOnceOnEachWorkerBeforeItsItems) {
    std::atomic<int> started{0};
    std::atomic<unsigned> seen{0};  // bit i: worker i ran on_start
    thread_local bool ready = false;
    std::atomic<bool> item_before_start{false};
    {
        ThreadPool pool(3, [&](std::size_t i) {
            ready = true;
            seen |= 1u << i;
            ++started;
        });
        auto item = [&](std::size_t, std::size_t) {
            if (!ready) item_before_start = true;
        };
        pool.parallel_for(300, item);
    }  // joined: every worker has started
    EXPECT_EQ(started.load(), 3);
    EXPECT_EQ(seen.load(), 0b111u);
    EXPECT_FALSE(item_before_start.load());
}

TEST(ThreadPool, LoopsInsideItemsAreHelpedByTheirWorker) {
    ThreadPool pool(2);
    std::atomic<int> inner{0};
    auto outer = [&](std::size_t, std::size_t) {
        auto leaf = [&](std::size_t, std::size_t) { ++inner; };
        pool.parallel_for(50, leaf);
    };
    pool.parallel_for(8, outer);  // every worker blocked in an inner loop must not deadlock
    EXPECT_EQ(inner.load(), 8 * 50);
}

TEST(InlineExecutor, RunsItemsInOrderOnTheCaller) {
    InlineExecutor executor;
    std::vector<std::size_t> order;
    const auto caller = std::this_thread::get_id();
    bool elsewhere = false;
    auto item = [&](std::size_t i, std::size_t worker) {
        order.push_back(i);
        elsewhere = elsewhere || worker != 0 || std::this_thread::get_id() != caller;
    };
    executor.parallel_for(5, item);
    EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
    EXPECT_FALSE(elsewhere);
}

/// Forwards to a pool and records what ran: items at once, the threads that ran them, and the
/// process's thread count while they ran.
class WatchedExecutor final : public Executor {
public:
    explicit WatchedExecutor(Executor& inner) : inner_(inner) {}
    [[nodiscard]] std::size_t workers() const noexcept override { return inner_.workers(); }
    void parallel_for(std::size_t count, ItemFunction fn) override {
        auto watched = [&](std::size_t i, std::size_t worker) {
            const int now = ++running_;
            int seen = most_running_.load();
            while (now > seen && !most_running_.compare_exchange_weak(seen, now)) {
            }
            const int threads = process_threads();
            {
                std::lock_guard lock(mutex_);
                thread_ids_.insert(std::this_thread::get_id());
                most_threads_ = std::max(most_threads_, threads);
            }
            fn(i, worker);
            --running_;
        };
        inner_.parallel_for(count, watched);
    }

    std::atomic<int> running_{0}, most_running_{0};
    std::mutex mutex_;
    std::set<std::thread::id> thread_ids_;
    int most_threads_ = 0;

private:
    Executor& inner_;
};

// The server's arrangement: one pool, many workers rendering at once. However many renders run
// together, only the pool's threads compute, never more than it has at a time, and the process
// holds the pool plus the waiting callers, not a team of threads per render.
TEST(ThreadPool, ConcurrentRendersNeverRunMoreComputeThreadsThanThePool) {
    Scene scene;
    scene.width = scene.height = 96;
    scene.camera.eye = {0, 0, 4};
    scene.lights = {Light{LightType::kPoint, {3, 4, 6}, {}, {1, 1, 1}}};
    scene.materials = {Material{}};
    scene.objects = {SceneObject{sphere_mesh({0, 0, 0}, 1.0, 24), glm::dmat4(1.0), 0}};
    RenderOptions alone;
    alone.threads = 1;
    RunControl control;
    const auto reference = render(scene, alone, control);
    ASSERT_TRUE(reference.has_value());

    constexpr std::size_t kPool = 2;
    constexpr int kCallers = 6;
    ThreadPool pool(kPool);
    WatchedExecutor watched(pool);
    const int before = process_threads();  // this test's threads and the pool's
    ASSERT_GT(before, 0);
    std::atomic<int> mismatches{0};
    std::vector<std::thread> callers;
    std::mutex caller_mutex;
    std::set<std::thread::id> caller_ids;
    for (int c = 0; c < kCallers; ++c)
        callers.emplace_back([&, c] {
            {
                std::lock_guard lock(caller_mutex);
                caller_ids.insert(std::this_thread::get_id());
            }
            RenderArena arena;
            for (int k = 0; k < 4; ++k) {
                RenderOptions o;
                o.executor = &watched;
                o.arena = &arena;
                o.shading = (c + k) % 2 == 0 ? Shading::kPhong : Shading::kGouraud;
                RunControl run;
                const auto r = render(scene, o, run);
                if (!r) {
                    ++mismatches;
                    continue;
                }
                if (o.shading == Shading::kPhong && r->image.rgb != reference->image.rgb)
                    ++mismatches;
            }
        });
    for (std::thread& t : callers) t.join();
    EXPECT_EQ(mismatches.load(), 0);
    EXPECT_GE(watched.most_running_.load(), 1);
    EXPECT_LE(watched.most_running_.load(), static_cast<int>(kPool));
    EXPECT_LE(watched.thread_ids_.size(), kPool);
    for (const auto& id : watched.thread_ids_) EXPECT_EQ(caller_ids.count(id), 0u);
    // Threads while the renders ran: those before, plus the callers; no per-render teams.
    EXPECT_LE(watched.most_threads_, before + kCallers);
    std::printf("threads: %d before, at most %d while %d renders shared a pool of %zu; at most "
                "%d items at once\n",
                before, watched.most_threads_, kCallers, kPool, watched.most_running_.load());
}

}  // namespace
}  // namespace shadelab::core
