// Hostile input on every POST route: malformed and deep JSON, huge numbers, NaN, wrong types,
// invalid UTF-8, duplicate keys, absurd dimensions, random byte mutations. Each gets a 4xx
// problem and the server stays healthy (no 500, no crash, no hang).
#include "server/server.h"

#include <random>

#include <gtest/gtest.h>

#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

using testing::Client;
using testing::Reply;

const std::vector<std::string> kPostRoutes = {"/v1/render", "/v1/fill", "/v1/transform",
                                              "/v1/check", "/v1/compare", "/v1/jobs"};

/// Hostile input is a 4xx problem, never anything else (no route answers 501 or any 5xx).
bool acceptable(const Reply& r) {
    return r.header("content-type") == "application/problem+json" && r.status >= 400 &&
           r.status < 500;
}

std::vector<std::string> hostile_bodies() {
    std::vector<std::string> b = {
        "", " ", "{", "}", "[", "{\"a\":}", "{\"a\" 1}", "{'a':1}", "{\"a\":1,}", "[1,2,]",
        "null", "true", "1", "\"str\"", "[]", "[{}]",
        "{\"width\": NaN}", "{\"width\": Infinity}", "{\"width\": -Infinity}",
        "{\"width\": 1e400}", "{\"width\": -1e400}", "{\"width\": 1e-400}",
        "{\"width\": 123456789012345678901234567890}", "{\"width\": 0x10}", "{\"width\": 01}",
        "{\"width\": \"64\"}", "{\"width\": [64]}", "{\"width\": {}}", "{\"width\": true}",
        "{\"width\": 64.5, \"height\": 64}", "{\"width\": -1, \"height\": 64}",
        "{\"width\": 0, \"height\": 0}", "{\"width\": 1000000000, \"height\": 1000000000}",
        "{\"width\": 8193, \"height\": 1}", "{\"width\": 8192, \"height\": 8192}",
        "{\"width\": 64, \"width\": 64}", "{\"a\": {\"b\": 1, \"b\": 2}}",
        "{\"s\": \"\xff\xfe\"}", "{\"s\": \"\xc0\xaf\"}", "{\"s\": \"\xed\xa0\x80\"}",
        "{\"s\": \"\\ud800\"}", "{\"s\": \"\\u0000\"}", std::string("{\"s\": \"a\0b\"}", 12),
        "\xef\xbb\xbf{}", "{\"kind\": \"render\", \"request\": 5}",
        "{\"kind\": [\"render\"], \"request\": {}}", "{\"kind\": \"render\"}",
        "{\"kind\": \"../../etc/passwd\", \"request\": {}}",
        "{\"shapes\": \"x\", \"width\": 8, \"height\": 8}",
        "{\"objects\": [{\"type\": \"sphere\", \"segments\": 1e12}], \"width\": 8, \"height\": 8}",
        "{\"image\": \"not base64!\", \"width\": 8, \"height\": 8}",
        "{\"problem\": {}, \"answer\": {\"matrix\": \"__import__('os')\"}}",
        "{\"point\": [1e308, 1e308, 1e308], \"rotation\": {\"axis\": [0, 0, 0], \"angle_deg\": 1}}",
    };
    b.push_back(std::string(65, '[') + std::string(65, ']'));
    b.push_back(std::string(100000, '['));
    std::string deep_object;
    for (int i = 0; i < 70; ++i) deep_object += "{\"a\":";
    deep_object += "1" + std::string(70, '}');
    b.push_back(deep_object);
    b.push_back("{\"s\": \"" + std::string(1 << 20, 'x') + "\"}");
    return b;
}

TEST(Hostile, EveryBodyOnEveryPostRouteIsA4xxProblem) {
    testing::RunningServer server(testing::test_config());
    Client client(server.port());
    for (const auto& route : kPostRoutes) {
        for (const auto& body : hostile_bodies()) {
            const Reply r = client.request(http::verb::post, route, body,
                                           {{"Content-Type", "application/json"}});
            EXPECT_TRUE(acceptable(r)) << route << " " << body.substr(0, 80) << " -> "
                                       << r.status << " " << r.body.substr(0, 200);
        }
    }
    EXPECT_EQ(client.get("/healthz").status, 200);
}

TEST(Hostile, RandomMutationsOfValidBodiesNeverBreakTheServer) {
    testing::RunningServer server(testing::test_config());
    Client client(server.port());
    const std::vector<std::pair<std::string, std::string>> seeds = {
        {"/v1/fill", R"({"width":64,"height":48,"background":[1,1,1],"algorithm":"parity",)"
                     R"("shapes":[{"contours":[[[4,4],[60,10],[30,44]]],"color":[1,0,0]}]})"},
        {"/v1/transform", R"({"point":[10,0,10],"rotation":{"axis":"x","angle_deg":60,)"
                          R"("through":[5,5,5]},"convention":"column","handedness":"right"})"},
        {"/v1/render", R"({"width":32,"height":32,"camera":{"eye":[0,0,5],"target":[0,0,0],)"
                       R"("up":[0,1,0]},"objects":[{"type":"sphere","radius":1,"segments":8}]})"},
    };
    std::mt19937 rng(20261215);
    const std::string alphabet = "{}[]\":,0123456789.-+eE truefalsnul\\\xff\x80";
    for (int i = 0; i < 300; ++i) {
        const auto& [route, seed] = seeds[static_cast<std::size_t>(i) % seeds.size()];
        std::string body = seed;
        const int edits = 1 + static_cast<int>(rng() % 4);
        for (int e = 0; e < edits; ++e) {
            const std::size_t at = rng() % body.size();
            switch (rng() % 3) {
                case 0: body[at] = alphabet[rng() % alphabet.size()]; break;
                case 1: body.erase(at, 1 + rng() % 3); break;
                default: body.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
            }
            if (body.empty()) body = "{";
        }
        const Reply r = client.post(route, body);
        // A mutation may still be a valid request (200); it must never be a 5xx of ours.
        EXPECT_TRUE(r.status < 500 || acceptable(r)) << route << " " << body << " -> " << r.status
                                                     << " " << r.body.substr(0, 200);
    }
    EXPECT_EQ(client.get("/healthz").status, 200);
}

TEST(Hostile, QueryStringsOnTheProblemsRoute) {
    testing::RunningServer server(testing::test_config());
    Client client(server.port());
    for (const char* q : {"?variant=3", "?variant=-1", "?variant=abc", "?variant=1&variant=2",
                          "?seed=1&count=0", "?seed=1&count=101", "?seed=1&count=1e9",
                          "?seed=99999999999999999999999", "?variant=%ff", "?variant=%",
                          "?seed=1&count=10&variant=1"}) {
        const Reply r = client.get(std::string("/v1/problems/rotation") + q);
        EXPECT_TRUE(acceptable(r)) << q << " -> " << r.status << " " << r.body;
    }
    EXPECT_EQ(client.get("/healthz").status, 200);
}

TEST(Hostile, HeaderJunkIsRefusedCleanly) {
    testing::RunningServer server(testing::test_config());
    for (const std::string& raw :
         {std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nBad Header: 1\r\n\r\n"),
          std::string("GET /healthz HTTP/1.1\r\nHost: x\r\n: novalue\r\n\r\n"),
          std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nX: \x01\x02\r\n\r\n"),
          std::string("POST /v1/fill HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n"),
          std::string("POST /v1/fill HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n"),
          std::string("POST /v1/fill HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
                      "zz\r\n")}) {
        const std::string answer =
            testing::raw_exchange(server.port(), raw, std::chrono::milliseconds(2000));
        const int status = testing::raw_status(answer);
        EXPECT_TRUE(status == 400 || status == 408) << raw << " -> " << answer.substr(0, 100);
    }
    Client client(server.port());
    EXPECT_EQ(client.get("/healthz").status, 200);
}

}  // namespace
}  // namespace shadelab::server
