#pragma once
/// \file
/// Accepts connections and starts one HttpSession per connection, each on its own strand.

#include <memory>

#include "server/app_state.h"
#include "server/beast.h"
#include "server/router.h"

namespace shadelab::server {

class Listener : public std::enable_shared_from_this<Listener> {
public:
    /// Opens, binds and listens on `endpoint`; throws boost::system::system_error on failure.
    Listener(net::io_context& ioc, tcp::endpoint endpoint, AppState& app, Router& router);

    /// Starts accepting.
    void start();
    /// Stops accepting (thread-safe); open sessions go on.
    void stop();
    /// The bound port (the ephemeral one when asked for port 0).
    [[nodiscard]] std::uint16_t port() const noexcept { return port_; }

private:
    void accept();

    net::io_context& ioc_;
    tcp::acceptor acceptor_;
    AppState& app_;
    Router& router_;
    std::uint16_t port_ = 0;
};

}  // namespace shadelab::server
