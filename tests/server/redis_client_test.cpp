// RedisClient's state listener (the service prints it as the `redis_up` / `redis_down` event
// lines): one call per change of `connected()`, the first outcome included, none while the
// state holds; a failure's text with a loss. Against a stand-in for Redis on a loopback port
// that answers PING (POSIX sockets, one connection), and a port nothing listens on (held
// bound, so that no other test's server can listen there meanwhile).
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "server/redis_client.h"
#include "tests/server/refused_port.h"

namespace shadelab::server {
namespace {

using namespace std::chrono_literals;

/// A TCP socket bound to 127.0.0.1:port (0: any) with SO_REUSEADDR; -1 when that fails.
int bound_socket(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    const int on = 1;
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (fd < 0 || ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) != 0 ||
        ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        if (fd >= 0) ::close(fd);
        return -1;
    }
    return fd;
}

/// Listens on 127.0.0.1 and answers "+PONG" to each PING of one connection, until stop(). Its
/// port stays held until destruction by a second socket bound to it that never listens (both
/// with SO_REUSEADDR, so the listener may listen beside it): after stop() a connect is refused,
/// and no bind to port 0 nor outgoing connection elsewhere is given the port.
class PingServer {
public:
    PingServer() {
        hold_fd_ = bound_socket(0);
        sockaddr_in addr{};
        socklen_t len = sizeof addr;
        if (hold_fd_ < 0 ||
            ::getsockname(hold_fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0 ||
            (listen_fd_ = bound_socket(ntohs(addr.sin_port))) < 0 || ::listen(listen_fd_, 4) != 0)
            throw std::runtime_error("cannot listen");
        port_ = ntohs(addr.sin_port);
        thread_ = std::thread([this] { serve(); });
    }
    ~PingServer() {
        stop();
        ::close(hold_fd_);
    }

    [[nodiscard]] int port() const { return port_; }

    /// Closes the connection and the listener: a connect is refused from now on.
    void stop() {
        if (!thread_.joinable()) return;
        ::shutdown(listen_fd_, SHUT_RDWR);
        if (const int c = conn_fd_.load(); c >= 0) ::shutdown(c, SHUT_RDWR);
        thread_.join();
        ::close(listen_fd_);
        if (const int c = conn_fd_.load(); c >= 0) ::close(c);
    }

private:
    void serve() {
        const int c = ::accept(listen_fd_, nullptr, nullptr);
        if (c < 0) return;
        conn_fd_ = c;
        // hiredis writes each command whole; PING is "*1\r\n$4\r\nPING\r\n" (14 bytes).
        constexpr std::string_view kPing = "*1\r\n$4\r\nPING\r\n";
        std::string got;
        char buf[256];
        for (;;) {
            const ssize_t n = ::read(c, buf, sizeof buf);
            if (n <= 0) return;
            got.append(buf, static_cast<std::size_t>(n));
            while (got.starts_with(kPing)) {
                got.erase(0, kPing.size());
                if (::write(c, "+PONG\r\n", 7) != 7) return;
            }
        }
    }

    int hold_fd_ = -1;
    int listen_fd_ = -1;
    std::atomic<int> conn_fd_{-1};
    int port_ = 0;
    std::thread thread_;
};

struct Told {
    bool up;
    std::string why;
};

TEST(RedisClientState, TellsTheFirstConnectionAndTheLossOnceEach) {
    PingServer server;
    RedisClient client(RedisAddress{"127.0.0.1", server.port(), "", 0}, 500ms, 2000ms);
    std::vector<Told> told;
    client.on_state_change([&](bool up, const std::string& why) { told.push_back({up, why}); });
    EXPECT_FALSE(client.connected());

    for (int i = 0; i < 3; ++i) {
        auto reply = client.command({"PING"});
        ASSERT_TRUE(reply) << reply.error();
        EXPECT_EQ(reply->str, "PONG");
    }
    ASSERT_EQ(told.size(), 1u);
    EXPECT_TRUE(told[0].up);
    EXPECT_EQ(told[0].why, "");
    EXPECT_TRUE(client.connected());

    server.stop();
    // The pooled connection is closed, and a new one refused: one loss.
    EXPECT_FALSE(client.command({"PING"}));
    // Within the backoff: refused at once, and no second call.
    EXPECT_FALSE(client.command({"PING"}));
    ASSERT_EQ(told.size(), 2u);
    EXPECT_FALSE(told[1].up);
    EXPECT_NE(told[1].why.find("Connection refused"), std::string::npos) << told[1].why;
    EXPECT_FALSE(client.connected());
    EXPECT_EQ(client.reconnects(), 0u);
}

TEST(RedisClientState, TellsAServerNeverReachedOnce) {
    const testing::RefusedPort nothing;  // nothing listens there, for the whole test
    RedisClient client(RedisAddress{"127.0.0.1", nothing.port(), "", 0}, 500ms, 2000ms);
    std::vector<Told> told;
    client.on_state_change([&](bool up, const std::string& why) { told.push_back({up, why}); });
    EXPECT_FALSE(client.command({"PING"}));
    EXPECT_FALSE(client.command({"PING"}));
    ASSERT_EQ(told.size(), 1u);
    EXPECT_FALSE(told[0].up);
    EXPECT_NE(told[0].why.find("cannot connect to Redis"), std::string::npos) << told[0].why;
}

}  // namespace
}  // namespace shadelab::server
