#pragma once
/// \file
/// One client connection: HTTP/1.1 with keep-alive, one request at a time (pipelined requests
/// wait in the read buffer, so pipelining is bounded by the header and body limits). Every phase
/// is timed: the wait for a next request (idle timeout), the header (header timeout, from its
/// first byte, so a trickling client is cut), the body, the write. Limits are set on the Beast
/// parser, so an oversized body is refused from its Content-Length without being read.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "server/app_state.h"
#include "server/beast.h"
#include "server/router.h"
#include "server/session_timer.h"

namespace shadelab::server {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
public:
    HttpSession(tcp::socket&& socket, AppState& app, Router& router);
    ~HttpSession();

    /// Starts reading requests (on the session's event loop).
    void start();

private:
    void wait_for_request();
    void read_header();
    void on_header(beast::error_code ec);
    void read_body();
    void on_body(beast::error_code ec);
    void dispatch();
    /// An error found before the request reached a route: answer `status` and close.
    void reject(int status, std::string detail);
    void send(Answer answer, bool close);
    void on_write(bool close, beast::error_code ec);
    /// Half-closes and discards what the client still sends (briefly), so that it reads our
    /// answer instead of a connection reset, then closes.
    void linger_close();
    /// Closes the connection at once (errors ignored: it is going away either way).
    void close_socket();
    void linger_read();
    /// Starts a timed phase (SessionTimer decides its deadline): past it, the pending operation
    /// is canceled and timer_.expired() is true. timer_.end() ends the phase (the real timer may
    /// keep waiting).
    void begin_phase(SessionTimer::Phase phase);
    void start_wait(SessionTimer::Wait wait);
    void log_access(const Answer& answer, std::size_t bytes) const;

    beast::tcp_stream stream_;
    beast::flat_buffer buffer_;
    std::optional<http::request_parser<http::string_body>> parser_;
    net::steady_timer wait_timer_;  ///< the session's one timer, moved as timer_ decides
    SessionTimer timer_;
    AppState& app_;
    Router& router_;
    std::string remote_;

    // The request being answered, for the response and the access log.
    std::chrono::steady_clock::time_point started_;
    std::string method_ = "-";
    std::string path_ = "-";
    unsigned version_ = 11;
    bool head_ = false;  ///< the request is HEAD: its answer goes without content
    bool keep_alive_ = false;
    std::shared_ptr<Response> out_;
    std::array<char, 16 * 1024> discard_{};
    std::size_t discarded_ = 0;
};

}  // namespace shadelab::server
