#include "tests/server/test_client.h"

#include <thread>

#include "api/json_reader.h"

namespace shadelab::server::testing {

Client::Client(std::uint16_t port, std::chrono::seconds timeout)
    : stream_(ioc_), timeout_(timeout) {
    stream_.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
}

Reply Client::request(http::verb method, const std::string& target, const std::string& body,
                      const Headers& headers) {
    Request req{method, target, 11};
    req.set(http::field::host, "127.0.0.1");
    bool has_type = false;
    for (const auto& [name, value] : headers) {
        req.insert(name, value);
        if (beast::iequals(name, "content-type")) has_type = true;
    }
    if (!body.empty() && !has_type) req.set(http::field::content_type, "application/json");
    req.body() = body;
    if (!body.empty() || method == http::verb::post) req.prepare_payload();
    stream_.expires_after(timeout_);
    http::write(stream_, req);
    http::response_parser<http::string_body> parser;
    parser.body_limit(std::numeric_limits<std::uint64_t>::max());
    if (method == http::verb::head) parser.skip(true);
    http::read(stream_, buffer_, parser);
    stream_.expires_never();
    Reply reply;
    const auto& res = parser.get();
    reply.status = static_cast<int>(res.result_int());
    for (const auto& field : res) {
        std::string name(field.name_string());
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        reply.headers[name] = std::string(field.value());
    }
    reply.body = res.body();
    return reply;
}

bool Client::closed_by_server(std::chrono::milliseconds wait) {
    stream_.expires_after(wait);
    char byte;
    beast::error_code ec;
    stream_.read_some(net::buffer(&byte, 1), ec);
    return ec == net::error::eof || ec == net::error::connection_reset;
}

std::string raw_exchange(std::uint16_t port, const std::string& bytes,
                         std::chrono::milliseconds wait, bool* closed) {
    net::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    net::write(stream.socket(), net::buffer(bytes));
    std::string out;
    const auto deadline = std::chrono::steady_clock::now() + wait;
    if (closed) *closed = false;
    for (;;) {
        const auto left = deadline - std::chrono::steady_clock::now();
        if (left <= std::chrono::steady_clock::duration::zero()) break;
        stream.expires_after(left);
        char buf[4096];
        beast::error_code ec;
        const std::size_t n = stream.read_some(net::buffer(buf), ec);
        out.append(buf, n);
        if (ec) {
            if (closed) *closed = ec != beast::error::timeout;
            break;
        }
    }
    return out;
}

int raw_status(const std::string& bytes) {
    if (bytes.rfind("HTTP/1.", 0) != 0 || bytes.size() < 12) return 0;
    return std::stoi(bytes.substr(9, 3));
}

void Gate::open() {
    {
        std::lock_guard lock(mutex_);
        open_ = true;
    }
    cv_.notify_all();
}

bool Gate::wait_for_waiters(int n, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return waiting_ >= n; });
}

bool Gate::wait_for_no_waiters(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return waiting_ == 0; });
}

int Gate::started() const {
    std::lock_guard lock(mutex_);
    return started_;
}

void Gate::wait(core::RunControl& control, bool& canceled) {
    std::unique_lock lock(mutex_);
    ++waiting_;
    ++started_;
    cv_.notify_all();
    control.set_progress(0.5);
    while (!open_ && !control.canceled()) cv_.wait_for(lock, std::chrono::milliseconds(2));
    --waiting_;
    canceled = control.canceled();
    cv_.notify_all();
}

namespace {

class GatedTask final : public api::Task {
public:
    GatedTask(std::shared_ptr<Gate> gate, bool image) : gate_(std::move(gate)), image_(image) {}
    std::expected<api::Output, api::Problem> run(core::RunControl& control) const override {
        bool canceled = false;
        gate_->wait(control, canceled);
        if (canceled) return std::unexpected(api::canceled_problem());
        if (image_) return api::ImageOutput{core::Image8(4, 4), {{"gated", true}}};
        return nlohmann::json{{"gated", true}};
    }

private:
    std::shared_ptr<Gate> gate_;
    bool image_;
};

class ImageTask final : public api::Task {
public:
    ImageTask(int w, int h) : w_(w), h_(h) {}
    std::expected<api::Output, api::Problem> run(core::RunControl&) const override {
        core::Image8 image(w_, h_);
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < w_; ++x)
                image.set(x, y, {static_cast<std::uint8_t>(x * 7), static_cast<std::uint8_t>(y * 3),
                                 static_cast<std::uint8_t>((x ^ y) & 0xff)});
        return api::ImageOutput{std::move(image), {{"pixels_filled", w_ * h_}}};
    }
    std::int64_t pixels() const override { return static_cast<std::int64_t>(w_) * h_; }

private:
    int w_, h_;
};

class DocTask final : public api::Task {
public:
    std::expected<api::Output, api::Problem> run(core::RunControl&) const override {
        return nlohmann::json{{"answer", 42}};
    }
};

}  // namespace

PrepareFn test_prepare(std::shared_ptr<Gate> gate) {
    return [gate](api::Kind kind, const nlohmann::json& body,
                  const api::Limits& limits) -> api::Prepared {
        if (!body.is_object() || !body.contains("test")) return api::prepare(kind, body, limits);
        api::Errors errors;
        api::ObjectReader r(body, "", errors);
        const auto what = r.one_of("test", {"gate", "image", "doc"});
        const auto w = r.integer("width", 1, limits.max_dimension, 8);
        const auto h = r.integer("height", 1, limits.max_dimension, 8);
        r.finish();
        if (!errors.empty()) return std::unexpected(errors.problem());
        if (*what == "gate") return std::make_unique<GatedTask>(gate, api::is_image_kind(kind));
        if (*what == "image")
            return std::make_unique<ImageTask>(static_cast<int>(*w), static_cast<int>(*h));
        return std::make_unique<DocTask>();
    };
}

ServerConfig gated_config(std::shared_ptr<Gate> gate) {
    ServerConfig c = test_config();
    c.prepare = test_prepare(std::move(gate));
    return c;
}

ServerConfig test_config() {
    ServerConfig c;
    c.host = "127.0.0.1";
    c.port = 0;
    c.io_threads = 2;
    c.workers = 2;
    c.access_log = false;
    c.header_timeout = std::chrono::milliseconds(300);
    c.body_timeout = std::chrono::milliseconds(300);
    c.idle_timeout = std::chrono::milliseconds(2000);
    c.write_timeout = std::chrono::milliseconds(2000);
    c.drain_timeout = std::chrono::milliseconds(5000);
    // The result cache would answer a repeated test task without running it; the tests of the
    // cache (cache_test.cpp) turn it on.
    c.cache_bytes = 0;
    return c;
}

RunningServer::RunningServer(ServerConfig config)
    : server_(std::make_unique<Server>(std::move(config))) {
    port_ = server_->start();
}

RunningServer::~RunningServer() { server_->stop(); }

DrainWait timed_drain(Server& server) {
    const auto start = std::chrono::steady_clock::now();
    const bool drained = server.wait_drained();
    return {drained, std::chrono::steady_clock::now() - start};
}

std::future<DrainWait> timed_drain_async(Server& server) {
    return std::async(std::launch::async, [&server] { return timed_drain(server); });
}

nlohmann::json wait_for_job(Client& client, const std::string& id,
                            const std::vector<std::string>& states,
                            std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    nlohmann::json last;
    while (std::chrono::steady_clock::now() < deadline) {
        const Reply r = client.get("/v1/jobs/" + id);
        if (r.status != 200) return r.json();
        last = r.json();
        for (const auto& s : states)
            if (last["status"] == s) return last;
    }
    return last;
}

}  // namespace shadelab::server::testing
