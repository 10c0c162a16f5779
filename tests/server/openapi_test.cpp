// GET /openapi.json: an OpenAPI 3.1 document whose paths and methods are exactly the router's
// route table (a route missing from the document, or documented and not served, fails).
#include "server/router.h"

#include <set>

#include <gtest/gtest.h>

#include "server/openapi_document.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

std::string lower_method(http::verb v) {
    std::string m(http::to_string(v));
    for (char& c : m) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return m;
}

const nlohmann::json& document() {
    static const nlohmann::json kDoc = nlohmann::json::parse(openapi_document());
    return kDoc;
}

TEST(OpenApi, IsVersion31WithInfo) {
    EXPECT_EQ(document()["openapi"].get<std::string>().rfind("3.1", 0), 0u);
    EXPECT_EQ(document()["info"]["version"], std::string(api::renderer_version()));
}

TEST(OpenApi, DocumentsExactlyTheRoutesTheRouterServes) {
    std::set<std::pair<std::string, std::string>> served, documented;
    for (const auto& r : Router::routes()) {
        served.emplace(std::string(r.pattern), lower_method(r.method));
        // Every GET route answers HEAD (the router serves it generically).
        if (r.method == http::verb::get) served.emplace(std::string(r.pattern), "head");
    }
    static const std::set<std::string> kMethods = {"get", "put", "post", "delete", "patch", "head",
                                                   "options", "trace"};
    for (const auto& [path, item] : document()["paths"].items())
        for (const auto& [method, op] : item.items())
            if (kMethods.contains(method)) documented.emplace(path, method);
    for (const auto& r : served)
        EXPECT_TRUE(documented.contains(r)) << "undocumented route " << r.second << " " << r.first;
    for (const auto& d : documented)
        EXPECT_TRUE(served.contains(d)) << "documented but not served " << d.second << " " << d.first;
}

TEST(OpenApi, EveryOperationHasResponsesAndEveryJsonPostARequestSchema) {
    for (const auto& [path, item] : document()["paths"].items()) {
        for (const auto& [method, op] : item.items()) {
            if (method == "parameters") continue;
            ASSERT_TRUE(op.contains("operationId")) << method << " " << path;
            ASSERT_TRUE(op.contains("responses")) << method << " " << path;
            EXPECT_FALSE(op["responses"].empty());
            if (method == "post" && path.find("/cancel") == std::string::npos) {
                ASSERT_TRUE(op.contains("requestBody")) << path;
                EXPECT_TRUE(op["requestBody"]["content"].contains("application/json")) << path;
            }
        }
    }
}

TEST(OpenApi, EveryLocalReferenceResolves) {
    std::vector<std::string> refs;
    std::function<void(const nlohmann::json&)> walk = [&](const nlohmann::json& v) {
        if (v.is_object()) {
            if (v.contains("$ref") && v["$ref"].is_string()) refs.push_back(v["$ref"]);
            for (const auto& [k, child] : v.items()) walk(child);
        } else if (v.is_array()) {
            for (const auto& child : v) walk(child);
        }
    };
    walk(document());
    EXPECT_FALSE(refs.empty());
    for (const auto& ref : refs) {
        ASSERT_EQ(ref.rfind("#/", 0), 0u) << ref;
        EXPECT_TRUE(document().contains(nlohmann::json::json_pointer(ref.substr(1)))) << ref;
    }
}

TEST(OpenApi, EveryOperationDocuments405ADefaultProblemAndNoSecurity) {
    EXPECT_TRUE(document().contains("security"));
    EXPECT_TRUE(document()["security"].empty());
    for (const auto& [path, item] : document()["paths"].items()) {
        for (const auto& [method, op] : item.items()) {
            if (method == "parameters") continue;
            EXPECT_TRUE(op["responses"].contains("405")) << method << " " << path;
            EXPECT_TRUE(op["responses"].contains("default")) << method << " " << path;
        }
    }
}

TEST(OpenApi, IsServedAtItsRoute) {
    ServerConfig c = testing::test_config();
    testing::RunningServer server(std::move(c));
    testing::Client client(server.port());
    const testing::Reply r = client.get("/openapi.json");
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.header("content-type"), "application/json");
    EXPECT_EQ(r.body, openapi_document());
}

}  // namespace
}  // namespace shadelab::server
