#pragma once
/// \file
/// A small synchronous HTTP/1.1 client (Boost.Beast) for the server tests, a fake Task the
/// tests control (it blocks until released), so that workers can be held busy deterministically,
/// and the fixture that starts a test server with a client per test.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/beast.h"
#include "server/config.h"
#include "server/server.h"

namespace shadelab::server::testing {

struct Reply {
    int status = 0;
    std::map<std::string, std::string> headers;  ///< names lower-case
    std::string body;

    [[nodiscard]] std::string header(const std::string& lower_name) const {
        auto it = headers.find(lower_name);
        return it == headers.end() ? std::string() : it->second;
    }
    [[nodiscard]] bool has(const std::string& lower_name) const {
        return headers.contains(lower_name);
    }
    [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(body); }
};

using Headers = std::vector<std::pair<std::string, std::string>>;

/// One keep-alive connection to 127.0.0.1:port.
class Client {
public:
    /// `timeout` bounds each request (writing it and reading its answer).
    explicit Client(std::uint16_t port, std::chrono::seconds timeout = std::chrono::seconds(30));
    /// Sends one request and reads its response. A JSON Content-Type is added to a non-empty
    /// body unless `headers` sets one.
    Reply request(http::verb method, const std::string& target, const std::string& body = "",
                  const Headers& headers = {});
    Reply get(const std::string& target, const Headers& headers = {}) {
        return request(http::verb::get, target, "", headers);
    }
    Reply post(const std::string& target, const std::string& body, const Headers& headers = {}) {
        return request(http::verb::post, target, body, headers);
    }
    /// True when the server closed this connection (a read sees EOF).
    bool closed_by_server(std::chrono::milliseconds wait);

private:
    net::io_context ioc_;
    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    std::chrono::seconds timeout_;
};

/// Writes `bytes` on a fresh connection and reads until the server closes or `wait` passes.
/// Returns what was read and, in `closed`, whether the server closed the connection.
std::string raw_exchange(std::uint16_t port, const std::string& bytes,
                         std::chrono::milliseconds wait, bool* closed = nullptr);

/// Parses the first response in raw bytes (status code; 0 if none).
int raw_status(const std::string& bytes);

/// Releases every GatedTask waiting on it.
class Gate {
public:
    void open();
    /// Blocks (bounded) until `n` tasks are waiting on the gate; false on timeout.
    bool wait_for_waiters(int n, std::chrono::milliseconds timeout = std::chrono::seconds(10));
    /// Blocks (bounded) until no task is waiting on the gate; false on timeout.
    bool wait_for_no_waiters(std::chrono::milliseconds timeout = std::chrono::seconds(10));
    /// Called by the tasks.
    void wait(core::RunControl& control, bool& canceled);
    [[nodiscard]] int started() const;

private:
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    bool open_ = false;
    int waiting_ = 0;
    int started_ = 0;
};

/// A prepare function for the tests. A body `{"test": "gate", ...}` prepares a task that blocks
/// on `gate` (polling cancellation; progress 0.5 while blocked); `{"test": "image", "width": w,
/// "height": h}` an image task with a deterministic gradient; `{"test":"doc"}` a JSON document.
/// Any other body goes to api::prepare (the real kinds).
PrepareFn test_prepare(std::shared_ptr<Gate> gate);

/// The configuration of in-process tests: 127.0.0.1, ephemeral port, no access log, short
/// timeouts.
ServerConfig test_config();

/// test_config() whose prepare step is test_prepare(gate): test tasks held by `gate`.
ServerConfig gated_config(std::shared_ptr<Gate> gate);

/// A Server started in the constructor, stopped in the destructor.
class RunningServer {
public:
    explicit RunningServer(ServerConfig config);
    ~RunningServer();
    [[nodiscard]] std::uint16_t port() const { return port_; }
    Server& server() { return *server_; }

private:
    std::unique_ptr<Server> server_;
    std::uint16_t port_ = 0;
};

/// How one Server::wait_drained() ended: its answer and how long the call took.
struct DrainWait {
    bool drained = false;
    std::chrono::steady_clock::duration took{};
};

/// Calls server.wait_drained() once and times it.
DrainWait timed_drain(Server& server);

/// timed_drain() on a thread of its own, started now: for a wait the test must wake.
std::future<DrainWait> timed_drain_async(Server& server);

/// The fixture of the HTTP route tests: for each test, a server started from gated_config(gate_)
/// (its test tasks held by `gate_`) and one keep-alive client of it. A test that needs other
/// limits starts a second server from gated_config(gate_) with them changed.
class GatedServerTest : public ::testing::Test {
protected:
    std::shared_ptr<Gate> gate_ = std::make_shared<Gate>();
    RunningServer server_{gated_config(gate_)};
    Client client_{server_.port()};
};

/// Polls GET /v1/jobs/{id} until its status is one of `states` (bounded); the last status body.
/// Each poll is one request on the kept-alive connection, back to back (no sleep); the timeout
/// is generous (it only fails a test, it paces nothing).
nlohmann::json wait_for_job(Client& client, const std::string& id,
                            const std::vector<std::string>& states,
                            std::chrono::milliseconds timeout = std::chrono::seconds(30));

/// Evaluates `done` until it is true or `timeout` passes (then false): a wait on an event that
/// is observable only by asking (a status route), yielding between polls, never sleeping.
template <class Pred>
bool eventually(Pred done, std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
        if (std::chrono::steady_clock::now() > deadline) return false;
        std::this_thread::yield();
    }
    return true;
}

}  // namespace shadelab::server::testing
