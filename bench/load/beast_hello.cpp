// A bare Boost.Beast HTTP/1.1 server answering every request with a small JSON body: the
// ceiling the load benchmark compares shadelab's GET /healthz with (same Beast, same threads,
// same design: one event loop per thread, connections handed out in turn; no routing, limits,
// metrics or logging). Usage: beast_hello [PORT] [THREADS].
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include <utility>  // before Asio: Boost 1.74 awaitable.hpp uses std::exchange unincluded

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace net = boost::asio;
using tcp = boost::asio::ip::tcp;

namespace {

class Session : public std::enable_shared_from_this<Session> {
public:
    explicit Session(tcp::socket&& socket) : stream_(std::move(socket)) {}
    void start() {
        net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->read(); });
    }

private:
    void read() {
        req_ = {};
        http::async_read(stream_, buffer_, req_,
                         [self = shared_from_this()](beast::error_code ec, std::size_t) {
                             if (ec) return;
                             self->respond();
                         });
    }
    void respond() {
        res_ = {http::status::ok, req_.version()};
        res_.set(http::field::content_type, "application/json");
        res_.body() = R"({"status":"ok"})";
        res_.keep_alive(req_.keep_alive());
        res_.prepare_payload();
        http::async_write(stream_, res_,
                          [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              if (ec || !self->res_.keep_alive()) return;
                              self->read();
                          });
    }
    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    http::request<http::string_body> req_;
    http::response<http::string_body> res_;
};

using Loops = std::vector<std::unique_ptr<net::io_context>>;

void accept(tcp::acceptor& acceptor, Loops& loops, std::size_t next) {
    acceptor.async_accept(*loops[next], [&acceptor, &loops, next](beast::error_code ec,
                                                                  tcp::socket socket) {
        if (!ec) std::make_shared<Session>(std::move(socket))->start();
        accept(acceptor, loops, (next + 1) % loops.size());
    });
}

}  // namespace

int main(int argc, char** argv) {
    const auto port = static_cast<unsigned short>(argc > 1 ? std::atoi(argv[1]) : 8081);
    const int threads = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
    Loops loops;
    for (int i = 0; i < threads; ++i) loops.push_back(std::make_unique<net::io_context>(1));
    tcp::acceptor acceptor(*loops.front(), {net::ip::make_address("127.0.0.1"), port});
    std::printf("{\"event\":\"listening\",\"address\":\"127.0.0.1\",\"port\":%u}\n",
                static_cast<unsigned>(acceptor.local_endpoint().port()));
    std::fflush(stdout);
    accept(acceptor, loops, 0);
    std::vector<net::executor_work_guard<net::io_context::executor_type>> guards;
    std::vector<std::thread> pool;
    for (auto& loop : loops) {
        guards.push_back(net::make_work_guard(*loop));
        pool.emplace_back([&loop = *loop] { loop.run(); });
    }
    for (auto& t : pool) t.join();
}
