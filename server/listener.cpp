#include "server/listener.h"

#include "server/http_session.h"

namespace shadelab::server {

Listener::Listener(std::vector<net::io_context*> loops, tcp::endpoint endpoint, AppState& app,
                   Router& router)
    : loops_(std::move(loops)), acceptor_(*loops_.front()), app_(app), router_(router) {
    acceptor_.open(endpoint.protocol());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind(endpoint);
    acceptor_.listen(net::socket_base::max_listen_connections);
    port_ = acceptor_.local_endpoint().port();
}

void Listener::start() {
    net::dispatch(acceptor_.get_executor(), [self = shared_from_this()] { self->accept(); });
}

void Listener::stop() {
    net::post(acceptor_.get_executor(), [self = shared_from_this()] {
        beast::error_code ignored;
        self->acceptor_.close(ignored);
    });
}

void Listener::accept() {
    net::io_context& loop = *loops_[next_loop_];
    next_loop_ = (next_loop_ + 1) % loops_.size();
    acceptor_.async_accept(loop, [self = shared_from_this()](beast::error_code ec,
                                                             tcp::socket socket) {
        if (ec == net::error::operation_aborted || !self->acceptor_.is_open()) return;
        if (!ec) {
            beast::error_code ignored;
            socket.set_option(tcp::no_delay(true), ignored);
            std::make_shared<HttpSession>(std::move(socket), self->app_, self->router_)->start();
        }
        // Errors such as EMFILE are transient: keep accepting.
        self->accept();
    });
}

}  // namespace shadelab::server
