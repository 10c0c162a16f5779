// The `shadelab serve` binary as a child process: the listening line, the JSON access log,
// configuration from the environment, and SIGTERM: work in flight completes, exit code 0.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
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
    /// Waits (bounded) for the exit; the exit code, or -1 on a timeout or a signal death.
    int wait_exit(std::chrono::milliseconds timeout) {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < deadline) {
            int status = 0;
            if (waitpid(pid_, &status, WNOHANG) == pid_) {
                reaped_ = true;
                return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        return -1;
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

TEST(ServeProcess, SigtermLetsWorkInFlightFinishThenExitsZero) {
    Child child({"serve", "--port", "0", "--workers", "1", "--no-access-log"});
    const std::uint16_t port = listening_port(child);
    // A render of a second or so, synchronous, on its own connection; and a queued job.
    const std::string render =
        R"({"width":2048,"height":2048,"camera":{"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0]},)"
        R"("lights":[{"type":"point","position":[5,5,5],"intensity":[1,1,1]}],)"
        R"("objects":[{"type":"sphere","radius":1.5,"segments":128}],"shading":"phong"})";
    int sync_status = 0;
    std::size_t sync_bytes = 0;
    std::thread sync([&] {
        testing::Client k(port);
        const auto r = k.post("/v1/render", render);
        sync_status = r.status;
        sync_bytes = r.body.size();
    });
    testing::Client probe(port);
    for (int i = 0; i < 1000; ++i) {
        if (probe.get("/metrics").body.find("shadelab_workers_busy 1") != std::string::npos) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const auto job = probe.post("/v1/jobs", R"({"kind":"transform","request":{"point":[1,0,0],)"
                                            R"("rotation":{"axis":"z","angle_deg":90}}})");
    ASSERT_EQ(job.status, 202);
    child.signal(SIGTERM);
    sync.join();
    EXPECT_EQ(sync_status, 200);  // the render in flight completed
    EXPECT_GT(sync_bytes, 1000u);
    EXPECT_EQ(child.wait_exit(std::chrono::seconds(30)), 0);
}

}  // namespace
}  // namespace shadelab::server
