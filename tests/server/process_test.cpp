// The `shadelab serve` binary as a child process: the listening line, the JSON access log,
// configuration from the environment, and SIGTERM: work in flight completes, exit code 0.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

/// A `shadelab serve` child with its stdout on a pipe.
class Child {
public:
    explicit Child(std::vector<std::string> args, std::vector<std::string> env = {}) {
        int fds[2];
        if (pipe(fds) != 0) return;
        pid_ = fork();
        if (pid_ == 0) {
            dup2(fds[1], STDOUT_FILENO);
            close(fds[0]);
            close(fds[1]);
            for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
            std::vector<char*> argv;
            static std::string exe = SHADELAB_EXE;
            argv.push_back(exe.data());
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            execv(exe.c_str(), argv.data());
            _exit(127);
        }
        close(fds[1]);
        out_ = fdopen(fds[0], "r");
    }
    ~Child() {
        if (pid_ > 0 && !reaped_) {
            kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
        }
        if (out_) fclose(out_);
    }
    /// The next stdout line ("" at EOF).
    std::string line() {
        char buf[65536];
        if (!out_ || !fgets(buf, sizeof buf, out_)) return "";
        std::string s(buf);
        if (!s.empty() && s.back() == '\n') s.pop_back();
        return s;
    }
    void signal(int sig) { kill(pid_, sig); }
    /// Waits (bounded) for the exit; the exit code, or -1 on a timeout or a signal death. The
    /// wait is a blocking waitpid on a thread of its own (no polling); past `timeout` the child
    /// is killed, which ends that wait.
    int wait_exit(std::chrono::milliseconds timeout) {
        auto status = std::async(std::launch::async, [pid = pid_] {
            int s = 0;
            return waitpid(pid, &s, 0) == pid ? s : -1;
        });
        bool in_time = status.wait_for(timeout) == std::future_status::ready;
        if (!in_time) kill(pid_, SIGKILL);
        const int s = status.get();
        reaped_ = true;
        return in_time && s != -1 && WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    }

private:
    pid_t pid_ = -1;
    FILE* out_ = nullptr;
    bool reaped_ = false;
};

std::uint16_t listening_port(Child& child) {
    const auto j = nlohmann::json::parse(child.line());
    EXPECT_EQ(j["event"], "listening");
    EXPECT_EQ(j["address"], "127.0.0.1");
    return j["port"].get<std::uint16_t>();
}

TEST(ServeProcess, PrintsTheListeningLineThenOneJsonLogLinePerRequest) {
    Child child({"serve", "--port", "0"});
    const std::uint16_t port = listening_port(child);
    ASSERT_NE(port, 0);
    {
        testing::Client client(port);
        EXPECT_EQ(client.get("/healthz").status, 200);
        EXPECT_EQ(client.get("/nope").status, 404);
    }
    auto first = nlohmann::json::parse(child.line());
    EXPECT_EQ(first["method"], "GET");
    EXPECT_EQ(first["path"], "/healthz");
    EXPECT_EQ(first["status"], 200);
    EXPECT_TRUE(first.contains("duration_ms") && first.contains("bytes") && first.contains("time"));
    EXPECT_EQ(nlohmann::json::parse(child.line())["status"], 404);
    child.signal(SIGTERM);
    EXPECT_EQ(child.wait_exit(std::chrono::seconds(10)), 0);
}

TEST(ServeProcess, ReadsItsConfigurationFromTheEnvironment) {
    Child child({"serve"}, {"SHADELAB_PORT=0", "SHADELAB_BODY_LIMIT=100",
                            "SHADELAB_ACCESS_LOG=0"});
    const std::uint16_t port = listening_port(child);
    testing::Client client(port);
    const auto r = client.post("/v1/transform", "{\"point\": [" + std::string(200, ' ') + "]}");
    EXPECT_EQ(r.status, 413);
    child.signal(SIGINT);
    EXPECT_EQ(child.wait_exit(std::chrono::seconds(10)), 0);
    EXPECT_EQ(nlohmann::json::parse(child.line())["event"], "stopped");  // no access-log lines
}

TEST(ServeProcess, RefusesBadFlags) {
    Child child({"serve", "--queue-depth", "0"});
    EXPECT_NE(child.wait_exit(std::chrono::seconds(10)), 0);
}

TEST(ServeProcess, SigtermWithIdleKeepAliveConnectionsExitsPromptly) {
    Child child({"serve", "--port", "0", "--no-access-log"});
    const std::uint16_t port = listening_port(child);
    testing::Client idle(port);
    EXPECT_EQ(idle.get("/healthz").status, 200);
    const auto start = std::chrono::steady_clock::now();
    child.signal(SIGTERM);
    EXPECT_EQ(child.wait_exit(std::chrono::seconds(10)), 0);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
}

/// One request on a connection of its own (during the drain every answer closes its connection).
testing::Reply once(std::uint16_t port, http::verb method, const std::string& target,
                    const std::string& body = "") {
    testing::Client k(port);
    return k.request(method, target, body);
}

std::string job_status(std::uint16_t port, const std::string& id) {
    return once(port, http::verb::get, "/v1/jobs/" + id).json().value("status", "");
}

// One worker: job A renders, job B (a transform) and a synchronous render S wait in the queue,
// in that order, when SIGTERM comes. Each precondition is asserted from outside (the job status
// route, /metrics); then every piece of work reaches its end during the drain and the results
// of both jobs are fetched on new connections. The drain lingers (--drain-linger 600, far past
// the test's waits) until both results are fetched, so the process exits after the last of
// S's answer and the two fetches, whichever order they come in, and never before a fetch.
/// The value of a gauge in /metrics text (NaN when absent).
double gauge(const std::string& metrics, const std::string& name) {
    const auto at = metrics.find("\n" + name + " ");
    if (at == std::string::npos) return std::nan("");
    return std::stod(metrics.substr(at + name.size() + 2));
}

TEST(ServeProcess, SigtermLetsRunningAndQueuedWorkFinishAndServesTheirResults) {
    // The synchronous render's thread, joined on every way out of the test (declared before the
    // child: a failed assertion kills the child first, which ends the request).
    int sync_status = 0;  // read after join()
    std::string sync_type;
    std::thread sync;
    struct Join {
        std::thread& t;
        ~Join() {
            if (t.joinable()) t.join();
        }
    } join_sync{sync};
    // Deadlines far away: the renders take a fraction of a second in the ci build, much longer
    // under the sanitizers; nothing here may be cut by a deadline.
    Child child({"serve", "--port", "0", "--workers", "1", "--compute-threads", "1",
                 "--no-access-log", "--cache-bytes", "0", "--job-deadline", "600",
                 "--drain-timeout", "900", "--drain-linger", "600"});
    const std::uint16_t port = listening_port(child);
    const std::string render =
        R"({"width":1536,"height":1536,"camera":{"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0]},)"
        R"("lights":[{"type":"point","position":[5,5,5],"intensity":[1,1,1]}],)"
        R"("objects":[{"type":"sphere","radius":1.5,"segments":128}],"shading":"phong"})";
    // A is four times S's pixels and sixteen times its faces (a few tenths of a second of one compute
    // thread in the ci build on an idle machine): the looks at its state below, which need it
    // running, take milliseconds, and the workers run below the test's own priority.
    const std::string long_render =
        R"({"width":2048,"height":2048,"camera":{"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0]},)"
        R"("lights":[{"type":"point","position":[5,5,5],"intensity":[1,1,1]}],)"
        R"("objects":[{"type":"sphere","radius":1.5,"segments":512}],"shading":"phong"})";
    testing::Client probe(port);
    const auto a = probe.post("/v1/jobs", R"({"kind":"render","request":)" + long_render + "}");
    ASSERT_EQ(a.status, 202) << a.body;
    const std::string id_a = a.json()["id"];
    ASSERT_TRUE(testing::eventually([&] {
        return probe.get("/v1/jobs/" + id_a).json()["status"] != "queued";
    }));
    ASSERT_EQ(probe.get("/v1/jobs/" + id_a).json()["status"], "running");
    const auto b = probe.post("/v1/jobs", R"({"kind":"transform","request":{"point":[1,0,0],)"
                                          R"("rotation":{"axis":"z","angle_deg":90}}})");
    ASSERT_EQ(b.status, 202) << b.body;
    const std::string id_b = b.json()["id"];
    sync = std::thread([port, render, &sync_status, &sync_type] {
        try {
            testing::Client k(port, std::chrono::seconds(600));
            const auto r = k.post("/v1/render", render);
            sync_status = r.status;
            sync_type = r.header("content-type");
        } catch (const std::exception& e) {
            sync_type = e.what();
        }
    });
    // S is queued behind B once the queue holds two items.
    ASSERT_TRUE(testing::eventually(
        [&] { return gauge(probe.get("/metrics").body, "shadelab_queue_depth") == 2.0; }));

    child.signal(SIGTERM);
    // The drain has begun once /readyz says so (the signal is taken by a thread of its own).
    ASSERT_TRUE(testing::eventually(
        [&] { return once(port, http::verb::get, "/readyz").status == 503; }));
    // Observed after the signal, so true when it came (a job only moves forward): A was running
    // on the one worker, B was waiting.
    EXPECT_EQ(job_status(port, id_a), "running");
    EXPECT_EQ(job_status(port, id_b), "queued");
    EXPECT_EQ(once(port, http::verb::post, "/v1/jobs",
                   R"({"kind":"transform","request":{"point":[1,0,0],)"
                   R"("rotation":{"axis":"z","angle_deg":90}}})").status, 503);

    // A finishes and its result is served; then B, whose answer is the rotated point.
    ASSERT_TRUE(testing::eventually([&] { return job_status(port, id_a) == "succeeded"; },
                                    std::chrono::seconds(300)));
    const auto result_a = once(port, http::verb::get, "/v1/jobs/" + id_a + "/result");
    EXPECT_EQ(result_a.status, 200);
    EXPECT_EQ(result_a.header("content-type"), "image/png");
    EXPECT_GT(result_a.body.size(), 1000u);
    ASSERT_TRUE(testing::eventually([&] { return job_status(port, id_b) == "succeeded"; },
                                    std::chrono::seconds(60)));
    const auto result_b = once(port, http::verb::get, "/v1/jobs/" + id_b + "/result");
    ASSERT_EQ(result_b.status, 200) << result_b.body;
    const auto point = result_b.json()["point"];
    ASSERT_TRUE(point.is_array() && point.size() == 3) << result_b.body;
    EXPECT_NEAR(point[0].get<double>(), 0.0, 1e-9);  // z by 90 degrees: (1,0,0) -> (0,1,0)
    EXPECT_NEAR(point[1].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(point[2].get<double>(), 0.0, 1e-9);

    // S, queued when the signal came, is answered; then, every result fetched, the process
    // exits 0 at once (not after the 600 s linger).
    sync.join();
    EXPECT_EQ(sync_status, 200);
    EXPECT_EQ(sync_type, "image/png");  // or the client's error
    EXPECT_EQ(child.wait_exit(std::chrono::seconds(60)), 0);
    const auto stopped = nlohmann::json::parse(child.line());  // no access-log lines
    EXPECT_EQ(stopped["event"], "stopped");
    EXPECT_EQ(stopped["unfetched"], 0);
}

// Two jobs finished before SIGTERM; one result is fetched during the drain (after the work
// ended, on a new connection), nobody fetches the other: the process waits the linger for it
// (1 s from the end of the work, which came before the signal), then exits 0.
TEST(ServeProcess, SigtermLingersForAnUnfetchedResultThenExits) {
    Child child({"serve", "--port", "0", "--no-access-log", "--drain-timeout", "600",
                 "--drain-linger", "1"});
    const std::uint16_t port = listening_port(child);
    const std::string transform = R"({"kind":"transform","request":{"point":[1,0,0],)"
                                  R"("rotation":{"axis":"z","angle_deg":90}}})";
    std::vector<std::string> ids;
    for (int i = 0; i < 2; ++i) {
        const auto r = once(port, http::verb::post, "/v1/jobs", transform);
        ASSERT_EQ(r.status, 202) << r.body;
        ids.push_back(r.json()["id"]);
    }
    for (const auto& id : ids)
        ASSERT_TRUE(testing::eventually([&] { return job_status(port, id) == "succeeded"; }));
    const auto start = std::chrono::steady_clock::now();
    child.signal(SIGTERM);
    ASSERT_TRUE(testing::eventually(
        [&] { return once(port, http::verb::get, "/readyz").status == 503; }));
    EXPECT_EQ(once(port, http::verb::get, "/v1/jobs/" + ids[0] + "/result").status, 200);
    EXPECT_EQ(child.wait_exit(std::chrono::seconds(60)), 0);
    EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
    const auto stopped = nlohmann::json::parse(child.line());  // no access-log lines
    EXPECT_EQ(stopped["event"], "stopped");
    EXPECT_EQ(stopped["unfetched"], 1);  // the one nobody fetched, lost with the process
}

}  // namespace
}  // namespace shadelab::server
