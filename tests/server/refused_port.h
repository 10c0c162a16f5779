#pragma once
/// \file
/// A loopback port nothing listens on, held for a test (the server tests' "Redis is not there").

#include <cstdint>

#include "server/beast.h"

namespace shadelab::server::testing {

/// A loopback port that refuses every connection while this object lives: a socket bound to it
/// that never listens, without SO_REUSEADDR, so that no other socket can bind the port meanwhile
/// (a port bound and released at once could be another test's server's by the time it is used).
class RefusedPort {
public:
    RefusedPort() {
        socket_.open(tcp::v4());  // a plain bind: no SO_REUSEADDR (an acceptor would set it)
        socket_.bind(tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
        port_ = socket_.local_endpoint().port();
    }
    [[nodiscard]] std::uint16_t port() const { return port_; }

private:
    net::io_context ioc_;
    tcp::socket socket_{ioc_};
    std::uint16_t port_ = 0;
};

}  // namespace shadelab::server::testing
