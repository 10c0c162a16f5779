// HTTP/1.1 as RFC 9110 and 9112 say, over a real socket with pipelined requests (so that a
// response framed wrongly shows as a misread next response): HEAD on every GET route, Host,
// no Content-Length on 204 and 304, a title for every problem status.
#include "server/router.h"

#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "api/problem.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

using testing::GatedServerTest;

/// One response cut out of a raw byte stream by its own framing.
struct RawResponse {
    int status = 0;
    std::string head;  ///< status line and headers, lower-cased names not guaranteed
    std::optional<std::size_t> content_length;
    std::string body;

    [[nodiscard]] std::string header(std::string name) const {
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        std::size_t pos = 0;
        while ((pos = head.find("\r\n", pos)) != std::string::npos) {
            pos += 2;
            const std::size_t colon = head.find(':', pos);
            const std::size_t end = head.find("\r\n", pos);
            if (colon == std::string::npos || end == std::string::npos || colon > end) break;
            std::string key = head.substr(pos, colon - pos);
            for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            if (key == name) {
                std::string v = head.substr(colon + 1, end - colon - 1);
                while (!v.empty() && v.front() == ' ') v.erase(0, 1);
                return v;
            }
        }
        return {};
    }
};

/// Splits `raw` into responses. `no_content[i]` says that response i answers a HEAD (so its
/// Content-Length describes the GET's content and no bytes follow). Fails the test on bytes
/// that do not start a response where one should start.
std::vector<RawResponse> split_responses(const std::string& raw, const std::vector<bool>& no_content) {
    std::vector<RawResponse> out;
    std::size_t pos = 0;
    while (pos < raw.size()) {
        EXPECT_EQ(raw.compare(pos, 9, "HTTP/1.1 "), 0)
            << "response " << out.size() << " starts with: " << raw.substr(pos, 40);
        if (raw.compare(pos, 9, "HTTP/1.1 ") != 0) break;
        const std::size_t end = raw.find("\r\n\r\n", pos);
        if (end == std::string::npos) break;
        RawResponse r;
        r.head = raw.substr(pos, end + 2 - pos);
        r.status = std::stoi(raw.substr(pos + 9, 3));
        const std::string cl = r.header("content-length");
        if (!cl.empty()) r.content_length = std::stoul(cl);
        pos = end + 4;
        const bool head = out.size() < no_content.size() && no_content[out.size()];
        const bool bodiless = head || r.status == 204 || r.status == 304;
        const std::size_t n = bodiless ? 0 : r.content_length.value_or(0);
        r.body = raw.substr(pos, n);
        pos += n;
        out.push_back(std::move(r));
    }
    return out;
}

class HttpRfcTest : public GatedServerTest {
protected:
    std::string exchange(const std::string& bytes) {
        return testing::raw_exchange(server_.port(), bytes, std::chrono::seconds(10));
    }
};

/// The GET routes without a path parameter, with a query they answer 200 to.
std::vector<std::string> plain_get_targets() {
    std::vector<std::string> out;
    for (const auto& r : Router::routes()) {
        if (r.method != http::verb::get || r.pattern.find('{') != std::string_view::npos)
            continue;
        std::string target(r.pattern);
        if (target == "/v1/problems/rotation") target += "?variant=1";
        // The image URLs need a scene: {"width": 4, "height": 4}, deflated and base64url-encoded.
        if (target.ends_with(".png")) target += "?scene=eNqrVirPTCnJULJSMNFRUMpIzUzPKAFxagFkoweC";
        out.push_back(target);
    }
    return out;
}

TEST_F(HttpRfcTest, HeadOnEveryGetRouteHasTheGetsHeadersAndNoContent) {
    const auto targets = plain_get_targets();
    ASSERT_GE(targets.size(), 6u);
    // Pipelined on one connection: HEAD t, GET t for every target, then a closing request.
    std::string bytes;
    std::vector<bool> head;
    for (const auto& t : targets) {
        bytes += "HEAD " + t + " HTTP/1.1\r\nHost: x\r\n\r\n";
        bytes += "GET " + t + " HTTP/1.1\r\nHost: x\r\n\r\n";
        head.push_back(true);
        head.push_back(false);
    }
    bytes += "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
    head.push_back(false);
    const auto responses = split_responses(exchange(bytes), head);
    ASSERT_EQ(responses.size(), head.size());
    for (std::size_t i = 0; i < targets.size(); ++i) {
        const RawResponse& h = responses[2 * i];
        const RawResponse& g = responses[2 * i + 1];
        SCOPED_TRACE(targets[i]);
        EXPECT_EQ(h.status, 200);
        EXPECT_EQ(h.status, g.status);
        EXPECT_TRUE(h.body.empty());
        EXPECT_EQ(h.header("content-type"), g.header("content-type"));
        // /metrics changes between the two requests (the counters count the HEAD itself).
        if (targets[i] != "/metrics") {
            EXPECT_EQ(h.content_length, g.content_length);
        }
        EXPECT_TRUE(h.content_length.has_value());
        EXPECT_EQ(h.header("x-shadelab-version"), g.header("x-shadelab-version"));
    }
    EXPECT_EQ(responses.back().status, 200);
}

TEST_F(HttpRfcTest, HeadOfAJobAndOfErrorsHasNoContent) {
    const auto submitted = client_.post("/v1/jobs", R"({"kind":"fill","request":{"test":"image","width":4,"height":3}})");
    ASSERT_EQ(submitted.status, 202) << submitted.body;
    const std::string id = submitted.json()["id"];
    ASSERT_EQ(testing::wait_for_job(client_, id, {"succeeded", "failed"})["status"], "succeeded");
    const std::string bytes =
        "HEAD /v1/jobs/" + id + " HTTP/1.1\r\nHost: x\r\n\r\n" +
        "HEAD /v1/jobs/" + id + "/result HTTP/1.1\r\nHost: x\r\n\r\n" +
        "HEAD /v1/jobs/0123456789abcdef0123456789abcdef HTTP/1.1\r\nHost: x\r\n\r\n" +
        "HEAD /v1/render HTTP/1.1\r\nHost: x\r\n\r\n" +  // a POST route: 405
        "HEAD /nowhere HTTP/1.1\r\nHost: x\r\n\r\n" +
        "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
    const auto r = split_responses(exchange(bytes), {true, true, true, true, true, false});
    ASSERT_EQ(r.size(), 6u);
    EXPECT_EQ(r[0].status, 200);
    EXPECT_EQ(r[1].status, 200);
    EXPECT_EQ(r[1].header("content-type"), "image/png");
    EXPECT_FALSE(r[1].header("etag").empty());
    EXPECT_EQ(r[2].status, 404);
    EXPECT_EQ(r[3].status, 405);
    EXPECT_EQ(r[3].header("allow"), "POST");
    EXPECT_EQ(r[4].status, 404);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_TRUE(r[i].body.empty()) << i;
    EXPECT_EQ(r[5].status, 200);
    EXPECT_EQ(r[5].body, R"({"status":"ok"})");
}

TEST_F(HttpRfcTest, AllowListsHeadBesideGet) {
    const auto r = client_.post("/healthz", "{}");
    EXPECT_EQ(r.status, 405);
    EXPECT_EQ(r.header("allow"), "GET, HEAD");
    EXPECT_EQ(client_.request(http::verb::put, "/v1/jobs/123").header("allow"),
              "GET, HEAD, DELETE");
}

TEST_F(HttpRfcTest, Http11NeedsExactlyOneHost) {
    const std::string bytes = "GET /healthz HTTP/1.1\r\n\r\n";
    const auto none = split_responses(exchange(bytes), {});
    ASSERT_EQ(none.size(), 1u);
    EXPECT_EQ(none[0].status, 400);
    EXPECT_EQ(none[0].header("content-type"), "application/problem+json");
    const auto two = split_responses(
        exchange("GET /healthz HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n"), {});
    ASSERT_EQ(two.size(), 1u);
    EXPECT_EQ(two[0].status, 400);
    // HTTP/1.0 does not need Host (RFC 9112 3.2 asks it of 1.1); the answer is 1.1 all the same.
    const std::string old =
        testing::raw_exchange(server_.port(), "GET /healthz HTTP/1.0\r\n\r\n",
                              std::chrono::seconds(10));
    EXPECT_EQ(testing::raw_status(old), 200) << old;
}

TEST_F(HttpRfcTest, NoContentLengthOn204Or304AndTheNextResponseIsReadRight) {
    const auto submitted =
        client_.post("/v1/jobs", R"({"kind":"fill","request":{"test":"image","width":5,"height":2}})");
    ASSERT_EQ(submitted.status, 202);
    const std::string id = submitted.json()["id"];
    ASSERT_EQ(testing::wait_for_job(client_, id, {"succeeded", "failed"})["status"], "succeeded");
    const std::string tag = client_.get("/v1/jobs/" + id + "/result").header("etag");
    ASSERT_FALSE(tag.empty());
    const std::string bytes =
        "GET /v1/jobs/" + id + "/result HTTP/1.1\r\nHost: x\r\nIf-None-Match: " + tag + "\r\n\r\n" +
        "DELETE /v1/jobs/" + id + " HTTP/1.1\r\nHost: x\r\n\r\n" +
        "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
    const auto r = split_responses(exchange(bytes), {});
    ASSERT_EQ(r.size(), 3u);
    EXPECT_EQ(r[0].status, 304);
    EXPECT_FALSE(r[0].content_length.has_value()) << r[0].head;
    EXPECT_EQ(r[0].header("etag"), tag);
    EXPECT_EQ(r[1].status, 204);
    EXPECT_FALSE(r[1].content_length.has_value()) << r[1].head;
    EXPECT_EQ(r[1].header("transfer-encoding"), "");
    EXPECT_EQ(r[2].status, 200);
    EXPECT_EQ(r[2].body, R"({"status":"ok"})");
}

TEST(ProblemTitles, EveryErrorStatusHasATitleOfItsOwn) {
    for (int status = 400; status <= 599; ++status) {
        api::Problem p;
        p.status = status;
        const std::string title = p.to_json()["title"];
        EXPECT_FALSE(title.empty()) << status;
        EXPECT_NE(title, "Error") << status;
    }
    api::Problem p;
    p.status = 406;
    EXPECT_EQ(p.to_json()["title"], "Not acceptable");
    p.status = 505;
    EXPECT_EQ(p.to_json()["title"], "HTTP version not supported");
}

}  // namespace
}  // namespace shadelab::server
