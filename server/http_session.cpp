#include "server/http_session.h"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "server/job_store.h"
#include "server/responses.h"

namespace shadelab::server {

namespace {

/// Lingering close: at most this long and this many bytes are read and dropped.
constexpr auto kLingerTime = std::chrono::milliseconds(1000);
constexpr std::size_t kLingerBytes = 4u << 20;
/// The first read of a request (the header parser reads on from there as it needs).
constexpr std::size_t kFirstReadBytes = 4096;

bool contains_comma(std::string_view s) { return s.find(',') != std::string_view::npos; }

}  // namespace

HttpSession::HttpSession(tcp::socket&& socket, AppState& app, Router& router)
    : stream_(std::move(socket)),
      wait_timer_(stream_.get_executor()),
      timer_(SessionTimer::Timeouts{app.config.idle_timeout, app.config.header_timeout,
                                    app.config.body_timeout, app.config.write_timeout,
                                    kLingerTime}),
      app_(app),
      router_(router) {
    ++app_.connections_open;
    ++app_.connections_accepted;
    beast::error_code ec;
    const auto ep = stream_.socket().remote_endpoint(ec);
    if (!ec) remote_ = ep.address().to_string() + ":" + std::to_string(ep.port());
}

HttpSession::~HttpSession() { --app_.connections_open; }

void HttpSession::close_socket() {
    beast::error_code ignored;
    stream_.socket().close(ignored);
}

void HttpSession::start() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->wait_for_request(); });
}

// One timer per session, moved lazily (SessionTimer decides: a phase sets its deadline, and the
// timer is moved only when it would wake later than that deadline; a timer that wakes early, for
// an earlier phase, waits again for the current one). In steady keep-alive traffic no timer is
// touched per request; moving it each phase cost a cancel, an allocation and a strand hand-off
// each time.
void HttpSession::begin_phase(SessionTimer::Phase phase) {
    if (const auto wait = timer_.begin(phase, net::steady_timer::clock_type::now()))
        start_wait(*wait);
}

void HttpSession::start_wait(SessionTimer::Wait wait) {
    wait_timer_.expires_at(wait.at);  // a wait already pending completes aborted, superseded
    // A weak reference: a waiting timer must not keep a closed connection alive.
    wait_timer_.async_wait([weak = weak_from_this(), generation = wait.generation](
                               beast::error_code ec) {
        auto self = weak.lock();
        if (!self) return;
        const auto wake = self->timer_.on_wake(generation, ec.failed(),
                                               net::steady_timer::clock_type::now());
        if (wake.wait_again) return self->start_wait(*wake.wait_again);
        if (!wake.expire) return;
        // Cancel the pending operation; its handler sees timer_.expired() and answers or closes.
        beast::error_code ignored;
        self->stream_.socket().cancel(ignored);
    });
}

void HttpSession::wait_for_request() {
    // A pipelined request may already be buffered.
    if (buffer_.size() > 0) return read_header();
    // Idle keep-alive: read the first bytes of the next request; silence closes quietly. A read,
    // not an async_wait for readability: asio re-registers the socket with epoll (a syscall) for
    // every wait, while a read after a drained socket simply waits for the next edge.
    begin_phase(SessionTimer::Phase::kIdle);
    stream_.socket().async_read_some(
        buffer_.prepare(kFirstReadBytes),
        [self = shared_from_this()](beast::error_code ec, std::size_t n) {
            self->timer_.end();
            self->buffer_.commit(n);
            if (ec || self->timer_.expired())
                return self->close_socket();
            self->read_header();
        });
}

void HttpSession::read_header() {
    parser_.emplace();
    parser_->header_limit(app_.config.header_limit);
    parser_->body_limit(app_.config.body_limit);
    method_ = "-";
    path_ = "-";
    version_ = 11;
    head_ = false;
    started_ = std::chrono::steady_clock::now();
    begin_phase(SessionTimer::Phase::kHeader);
    http::async_read_header(stream_, buffer_, *parser_,
                            [self = shared_from_this()](beast::error_code ec, std::size_t) {
                                self->on_header(ec);
                            });
}

void HttpSession::on_header(beast::error_code ec) {
    timer_.end();
    if (timer_.expired())
        return reject(408, "the request header was not received within the header timeout");
    if (ec == http::error::end_of_stream || ec == net::error::eof)
        return close_socket();
    if (ec == http::error::header_limit)
        return reject(431, "the request line and headers exceed " +
                               std::to_string(app_.config.header_limit) + " bytes");
    if (ec == http::error::body_limit)
        return reject(413, "the body exceeds the limit of " +
                               std::to_string(app_.config.body_limit) + " bytes");
    if (ec && ec.category() == http::make_error_code(http::error::bad_method).category()) {
        // Beast already refuses Content-Length with chunked Transfer-Encoding, and differing
        // Content-Lengths: both are 400 with the connection closed.
        return reject(400, "malformed HTTP request: " + ec.message());
    }
    if (ec)
        return close_socket();

    const auto& req = parser_->get();
    method_ = std::string(req.method_string());
    path_ = std::string(req.target().substr(0, std::min<std::size_t>(req.target().find('?'), 512)));
    version_ = req.version();
    head_ = req.method() == http::verb::head;

    // Request smuggling defenses Beast leaves to us: it accepts a repeated Content-Length with
    // the same value ("5" twice, or "5, 5"), and a Transfer-Encoding whose last coding is not
    // chunked. the v1 API: a second Content-Length, or one with Transfer-Encoding, is a 400 and
    // the connection closes.
    const auto cl_count = std::distance(req.equal_range(http::field::content_length).first,
                                        req.equal_range(http::field::content_length).second);
    const auto te_count = std::distance(req.equal_range(http::field::transfer_encoding).first,
                                        req.equal_range(http::field::transfer_encoding).second);
    if (cl_count > 1 ||
        (cl_count == 1 && contains_comma(req[http::field::content_length])))
        return reject(400, "more than one Content-Length");
    if (cl_count > 0 && te_count > 0)
        return reject(400, "Content-Length together with Transfer-Encoding");
    if (te_count > 0 && !parser_->chunked())
        return reject(400, "the only Transfer-Encoding accepted is chunked (last)");
    if (version_ < 10 || version_ > 11) return reject(505, "only HTTP/1.0 and HTTP/1.1");
    // RFC 9112 3.2: an HTTP/1.1 request without Host, or any request with more than one, is 400.
    const auto host_count = std::distance(req.equal_range(http::field::host).first,
                                          req.equal_range(http::field::host).second);
    if (host_count > 1 || (version_ == 11 && host_count == 0))
        return reject(400, "an HTTP/1.1 request needs exactly one Host header");

    if (parser_->is_done()) return dispatch();

    // curl and others wait for "100 Continue" before a large body.
    if (beast::iequals(req[http::field::expect], "100-continue")) {
        auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_,
                                                                       version_);
        begin_phase(SessionTimer::Phase::kWrite);
        http::async_write(stream_, *cont,
                          [self = shared_from_this(), cont](beast::error_code wec, std::size_t) {
                              self->timer_.end();
                              if (wec || self->timer_.expired())
                                  return self->close_socket();
                              self->read_body();
                          });
        return;
    }
    read_body();
}

void HttpSession::read_body() {
    begin_phase(SessionTimer::Phase::kBody);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                         self->on_body(ec);
                     });
}

void HttpSession::on_body(beast::error_code ec) {
    timer_.end();
    if (timer_.expired())
        return reject(408, "the request body was not received within the body timeout");
    if (ec == http::error::body_limit)
        return reject(413, "the body exceeds the limit of " +
                               std::to_string(app_.config.body_limit) + " bytes");
    if (ec == http::error::end_of_stream || ec == http::error::partial_message ||
        ec == net::error::eof)
        return close_socket();
    if (ec && ec.category() == http::make_error_code(http::error::bad_method).category())
        return reject(400, "malformed HTTP body: " + ec.message());
    if (ec)
        return close_socket();
    dispatch();
}

void HttpSession::dispatch() {
    Request req = parser_->release();
    keep_alive_ = req.keep_alive();
    ++app_.in_flight;
    router_.handle(std::move(req), [self = shared_from_this()](Answer answer) {
        // From the I/O thread (at once) or from a worker (queued work): back to the session's
        // event loop.
        net::post(self->stream_.get_executor(),
                  [self, answer = std::move(answer)]() mutable {
                      self->send(std::move(answer), false);
                  });
    });
}

void HttpSession::reject(int status, std::string detail) {
    keep_alive_ = false;
    Answer answer{problem_response(status, std::move(detail)), "unmatched", ""};
    if (status == 408) answer.response.set(http::field::connection, "close");
    // send() counts in_flight down for dispatched requests only.
    ++app_.in_flight;
    send(std::move(answer), true);
}

void HttpSession::send(Answer answer, bool close) {
    close = close || !keep_alive_ || app_.draining;
    const std::size_t body_bytes = answer.response.body().size();
    finalize_response(answer.response, version_, !close, head_);
    out_ = std::make_shared<Response>(std::move(answer.response));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    app_.metrics.observe_request(answer.route, method_, static_cast<int>(out_->result_int()),
                                 seconds);
    log_access(answer, head_ ? 0 : body_bytes);
    // The write phase: a client that does not read its answer is cut by the session timer.
    begin_phase(SessionTimer::Phase::kWrite);
    http::async_write(stream_, *out_,
                      [self = shared_from_this(), close](beast::error_code ec, std::size_t) {
                          self->on_write(close, ec);
                      });
}

void HttpSession::on_write(bool close, beast::error_code ec) {
    timer_.end();
    out_.reset();
    if (--app_.in_flight == 0) app_.idle.notify();  // a drain may be waiting for it
    if (ec)
        return close_socket();
    if (close) return linger_close();
    wait_for_request();
}

void HttpSession::linger_close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    begin_phase(SessionTimer::Phase::kLinger);
    linger_read();
}

void HttpSession::linger_read() {
    stream_.socket().async_read_some(
        net::buffer(discard_), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
            self->discarded_ += n;
            if (ec || self->timer_.expired() || self->discarded_ >= kLingerBytes) {
                self->timer_.end();
                self->close_socket();
                return;
            }
            self->linger_read();
        });
}

void HttpSession::log_access(const Answer& answer, std::size_t bytes) const {
    if (!app_.config.access_log) return;
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_)
            .count();
    nlohmann::json line = {
        {"time", rfc3339(std::chrono::system_clock::now())},
        {"remote", remote_},
        {"method", method_},
        {"path", path_},
        {"status", out_->result_int()},
        {"duration_ms", std::round(ms * 1000.0) / 1000.0},
        {"bytes", bytes},
    };
    if (!answer.job_id.empty()) line["job_id"] = answer.job_id;
    app_.access_log.write(line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace shadelab::server
