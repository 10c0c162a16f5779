#pragma once
/// \file
/// Accepts connections and starts one HttpSession per connection, handing connections to the
/// I/O threads' event loops in turn (a session then stays on its loop).

#include <memory>
#include <vector>

#include "server/app_state.h"
#include "server/beast.h"
#include "server/router.h"

namespace shadelab::server {

class Listener : public std::enable_shared_from_this<Listener> {
public:
    /// Opens, binds and listens on `endpoint` (accepting on the first loop); throws
    /// boost::system::system_error on failure. `loops` is not empty.
    Listener(std::vector<net::io_context*> loops, tcp::endpoint endpoint, AppState& app,
             Router& router);

    /// Starts accepting.
    void start();
    /// Stops accepting (thread-safe); open sessions go on.
    void stop();
    /// The bound port (the ephemeral one when asked for port 0).
    [[nodiscard]] std::uint16_t port() const noexcept { return port_; }

private:
    void accept();

    std::vector<net::io_context*> loops_;
    std::size_t next_loop_ = 0;  ///< the loop of the next connection (round robin)
    tcp::acceptor acceptor_;
    AppState& app_;
    Router& router_;
    std::uint16_t port_ = 0;
};

}  // namespace shadelab::server
