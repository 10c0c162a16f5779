// The playground's service side over HTTP: the page and KaTeX as compiled into the binary (bytes
// equal to the files on disk, ETag and 304, types), and the GET image routes (byte equality with
// the POST, the immutable caching, 304, the 414 URL limit, malformed scenes: 4xx problems, never
// a 500).
#include "server/server.h"

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <zlib.h>

#include "api/scene_url.h"
#include "server/static_files.h"
#include "tests/server/test_client.h"

namespace shadelab::server {
namespace {

namespace fs = std::filesystem;
using testing::Client;
using testing::Reply;

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    EXPECT_TRUE(in) << p;
    return {std::istreambuf_iterator<char>(in), {}};
}

void expect_problem(const Reply& r, int status, const std::string& words = "") {
    EXPECT_EQ(r.status, status) << r.body;
    EXPECT_EQ(r.header("content-type"), "application/problem+json") << r.body;
    if (r.header("content-type") != "application/problem+json") return;
    const auto j = r.json();
    EXPECT_EQ(j["status"], status);
    if (!words.empty()) {
        EXPECT_NE(j["detail"].get<std::string>().find(words), std::string::npos) << r.body;
    }
}

constexpr const char* kTriangle =
    R"({ "width": 64, "height": 48, "background": [1, 1, 1],
         "shapes": [ { "contours": [[[4, 4], [60, 10], [30, 44]]], "color": [1, 0, 0] } ] })";
constexpr const char* kSphere =
    R"({"width": 48, "height": 40, "objects": [{"type": "sphere", "segments": 12}],
        "lights": [{"type": "point", "position": [5, 5, 5], "intensity": [1, 1, 1]}],
        "shading": "gouraud"})";

/// base64url (unpadded) of zlib's compress2 at `level`: an encoder independent of the server's.
std::string kroki(const std::string& text, int level = 9) {
    uLongf size = compressBound(static_cast<uLong>(text.size()));
    std::string z(size, '\0');
    compress2(reinterpret_cast<Bytef*>(z.data()), &size,
              reinterpret_cast<const Bytef*>(text.data()), static_cast<uLong>(text.size()), level);
    z.resize(size);
    static constexpr char kA[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
    std::string out;
    unsigned acc = 0;
    int bits = 0;
    for (unsigned char c : z) {
        acc = (acc << 8) | c;
        bits += 8;
        while (bits >= 6) out += kA[(acc >> (bits -= 6)) & 63];
    }
    if (bits > 0) out += kA[(acc << (6 - bits)) & 63];
    return out;
}

class Playground : public ::testing::Test {
protected:
    static ServerConfig config() {
        ServerConfig c = testing::test_config();
        c.body_limit = 256 << 10;
        return c;
    }
    testing::RunningServer server_{config()};
    Client client_{server_.port()};
};

TEST_F(Playground, TheIndexIsTheEmbeddedPageWithETagAnd304) {
    const Reply r = client_.get("/");
    ASSERT_EQ(r.status, 200);
    EXPECT_EQ(r.header("content-type"), "text/html; charset=utf-8");
    EXPECT_EQ(r.body, read_file(fs::path(SHADELAB_SOURCE_DIR) / "web/index.html"));
    EXPECT_EQ(r.header("cache-control"), "no-cache");
    EXPECT_EQ(r.header("x-content-type-options"), "nosniff");
    const std::string tag = r.header("etag");
    EXPECT_TRUE(std::regex_match(tag, std::regex("\"[0-9a-f]{32}\""))) << tag;
    EXPECT_EQ(client_.get("/static/index.html").body, r.body);

    const Reply again = client_.get("/", {{"If-None-Match", tag}});
    EXPECT_EQ(again.status, 304);
    EXPECT_TRUE(again.body.empty());
    EXPECT_EQ(again.header("etag"), tag);
    EXPECT_EQ(client_.get("/", {{"If-None-Match", "\"other\""}}).status, 200);
}

TEST_F(Playground, EveryFileOfTheManifestIsServedAsOnDisk) {
    // web/files.cmake, read here: each listed file is served at /static/<path>, byte for byte.
    const std::string manifest = read_file(fs::path(SHADELAB_SOURCE_DIR) / "web/files.cmake");
    const auto list = manifest.substr(manifest.find("set(SHADELAB_WEB_FILES"));
    std::istringstream lines(list.substr(0, list.find(')')));
    std::string line;
    std::getline(lines, line);  // the set( line
    int served = 0;
    while (std::getline(lines, line)) {
        const auto b = line.find_first_not_of(" \t");
        if (b == std::string::npos || line[b] == '#') continue;
        const std::string path = line.substr(b, line.find_first_of(" \t#", b) - b);
        const Reply r = client_.get("/static/" + path);
        EXPECT_EQ(r.status, 200) << path;
        EXPECT_EQ(r.body, read_file(fs::path(SHADELAB_SOURCE_DIR) / "web" / path)) << path;
        EXPECT_FALSE(r.header("content-type").empty()) << path;
        ++served;
    }
    EXPECT_GE(served, 1);
    // Every embedded file has a known type.
    for (const StaticFile& f : static_files()) EXPECT_FALSE(f.content_type.empty()) << f.url;
}

TEST_F(Playground, KatexIsDebiansFilesWithItsFonts) {
    const fs::path katex = "/usr/share/javascript/katex";
    const Reply js = client_.get("/static/katex/katex.min.js");
    ASSERT_EQ(js.status, 200);
    EXPECT_EQ(js.header("content-type"), "text/javascript; charset=utf-8");
    EXPECT_EQ(js.body, read_file(katex / "katex.min.js"));
    const Reply css = client_.get("/static/katex/katex.min.css");
    ASSERT_EQ(css.status, 200);
    EXPECT_EQ(css.header("content-type"), "text/css; charset=utf-8");
    // Every WOFF2 font the stylesheet names is served (the stylesheet is its own reference).
    const std::regex font(R"(url\((fonts/[A-Za-z0-9_-]+\.woff2)\))");
    int fonts = 0;
    for (auto it = std::sregex_iterator(css.body.begin(), css.body.end(), font);
         it != std::sregex_iterator(); ++it) {
        const std::string rel = (*it)[1];
        const Reply f = client_.get("/static/katex/" + rel);
        EXPECT_EQ(f.status, 200) << rel;
        EXPECT_EQ(f.header("content-type"), "font/woff2") << rel;
        EXPECT_EQ(f.body, read_file(katex / rel)) << rel;
        ++fonts;
    }
    EXPECT_EQ(fonts, 20);
}

TEST_F(Playground, OtherStaticPathsAre404) {
    for (const char* p : {"/static/", "/static/nope.js", "/static/../openapi.json",
                          "/static/katex//katex.min.js", "/static/katex", "/index.html"})
        expect_problem(client_.get(p), 404);
    // A query string does not change the file.
    EXPECT_EQ(client_.get("/static/katex/katex.min.css?v=2").status, 200);
}

TEST_F(Playground, GetImagesAreThePostsBytesAndETag) {
    for (const auto& [kind, body] : {std::pair{"fill", kTriangle}, std::pair{"render", kSphere}}) {
        const Reply post = client_.post(std::string("/v1/") + kind, body);
        ASSERT_EQ(post.status, 200) << post.body;
        const Reply get = client_.get(std::string("/v1/") + kind + ".png?scene=" + kroki(body));
        ASSERT_EQ(get.status, 200) << get.body;
        EXPECT_EQ(get.header("content-type"), "image/png");
        EXPECT_EQ(get.body, post.body) << kind;
        EXPECT_EQ(get.header("etag"), post.header("etag"));
        EXPECT_EQ(get.header("cache-control"), "public, max-age=31536000, immutable");
        EXPECT_EQ(get.header("vary"), "Accept");
        // Other compressors and padding: the same answer.
        const Reply fast = client_.get(std::string("/v1/") + kind + ".png?scene=" + kroki(body, 1));
        EXPECT_EQ(fast.body, post.body);
        // The JSON envelope, as the POST gives it.
        const Reply env_post =
            client_.post(std::string("/v1/") + kind, body, {{"Accept", "application/json"}});
        const Reply env_get = client_.get(std::string("/v1/") + kind + ".png?scene=" + kroki(body),
                                          {{"Accept", "application/json"}});
        EXPECT_EQ(env_get.json()["png_base64"], env_post.json()["png_base64"]);
        EXPECT_EQ(env_get.header("etag"), env_post.header("etag"));
        // A matching If-None-Match: 304 with the tag, nothing rendered.
        const Reply cached = client_.get(std::string("/v1/") + kind + ".png?scene=" + kroki(body),
                                         {{"If-None-Match", post.header("etag")}});
        EXPECT_EQ(cached.status, 304);
        EXPECT_TRUE(cached.body.empty());
        EXPECT_EQ(cached.header("etag"), post.header("etag"));
        EXPECT_EQ(cached.header("cache-control"), "public, max-age=31536000, immutable");
    }
    // Python's zlib.compress + urlsafe_b64encode with its padding, percent-encoded in the URL.
    const std::string py = "eNqrVirPTCnJULJSsNBRUMpIzUzPKAFyTICc4ozEgtRiICc6thYA6YcLrA%3D%3D";
    const Reply r = client_.get("/v1/fill.png?scene=" + py);
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(r.body, client_.post("/v1/fill", R"({"width": 8, "height": 4, "shapes": []})").body);
}

TEST_F(Playground, PngCompressionIsTheSameParameterAsOnThePost) {
    const Reply post = client_.post("/v1/fill?png_compression=9", kTriangle);
    const Reply get = client_.get("/v1/fill.png?png_compression=9&scene=" + kroki(kTriangle));
    ASSERT_EQ(get.status, 200);
    EXPECT_EQ(get.body, post.body);
    EXPECT_EQ(get.header("etag"), post.header("etag"));
    EXPECT_NE(get.header("etag"), client_.post("/v1/fill", kTriangle).header("etag"));
    expect_problem(client_.get("/v1/fill.png?scene=" + kroki(kTriangle) + "&zoom=2"), 422);
}

TEST_F(Playground, UrlsOverTheLimitAre414SayingToPost) {
    // The default limit: 8192 bytes of request target.
    const std::string head = "/v1/render.png?scene=";
    const std::string at_limit = head + std::string(8192 - head.size(), 'A');
    // At the limit the URL is read (and its scene found wanting); one byte more is a 414.
    expect_problem(client_.get(at_limit), 422);
    expect_problem(client_.get(at_limit + "A"), 414, "POST the JSON body to /v1/render instead");
    expect_problem(client_.get("/v1/fill.png?scene=" + std::string(9000, 'A')), 414, "/v1/fill");
}

TEST_F(Playground, MalformedScenesAre4xxProblemsNever500) {
    const std::string good = kroki(kTriangle);
    std::string corrupt = good;
    corrupt[corrupt.size() / 2] = corrupt[corrupt.size() / 2] == 'A' ? 'B' : 'A';
    const std::vector<std::pair<std::string, int>> cases = {
        {"", 422},                                       // no scene at all
        {"?scene=", 422},                                // empty
        {"?scene=" + good.substr(0, good.size() / 2), 422},  // truncated
        {"?scene=" + corrupt, 422},                      // a flipped byte: data error or Adler-32
        {"?scene=eNqr%2BVir", 422},                      // '+' of standard base64
        {"?scene=eNqr%20Vir", 422},                      // a space
        {"?scene=eNqrV", 422},                           // an impossible length
        {"?scene=eNqrVi%3D", 422},                       // incomplete padding
        {"?scene=%zz", 400},                             // bad percent-encoding of the query
        {"?scene=" + kroki("{\"width\": 4,"), 400},      // valid encoding of malformed JSON
        {"?scene=" + kroki(std::string(300 << 10, ' ')), 413},  // inflates past the body limit
        {"?scene=" + good + "&scene=" + good, 400},      // repeated parameter
    };
    for (const auto& [query, status] : cases) {
        const Reply r = client_.get("/v1/fill.png" + query);
        expect_problem(r, status);
        EXPECT_EQ(r.header("cache-control").find("immutable"), std::string::npos) << query;
        if (status == 422 && r.header("content-type") == "application/problem+json") {
            EXPECT_EQ(r.json()["errors"][0]["pointer"], "/scene") << query;
        }
    }
    // A well-encoded scene with an unknown field: the pointer is into the decoded body.
    const std::string unknown_field = R"({"width": 4, "height": 4, "shapez": []})";
    const Reply unknown = client_.get("/v1/fill.png?scene=" + kroki(unknown_field));
    expect_problem(unknown, 422);
    EXPECT_EQ(unknown.json()["errors"][0]["pointer"], "/shapez");
}

TEST_F(Playground, StepsAreJsonOnThePostAndRefusedByTheImageUrl) {
    const std::string body =
        R"({"width": 16, "height": 12, "visualize": "steps",
            "shapes": [{"contours": [[[2, 2], [14, 3], [6, 11]]], "color": [1, 0, 0]}]})";
    const Reply post = client_.post("/v1/fill", body);
    ASSERT_EQ(post.status, 200) << post.body;
    EXPECT_EQ(post.header("content-type"), "application/json");
    EXPECT_EQ(post.json()["algorithm"], "parity");
    EXPECT_FALSE(post.json()["fills"][0]["rows"].empty());
    const Reply get = client_.get("/v1/fill.png?scene=" + kroki(body));
    expect_problem(get, 422);
    EXPECT_EQ(get.json()["errors"][0]["pointer"], "/visualize");
}

}  // namespace
}  // namespace shadelab::server
