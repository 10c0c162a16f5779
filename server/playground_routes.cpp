#include "server/playground_routes.h"

#include <optional>
#include <string>

#include "api/json_parse.h"
#include "api/scene_url.h"
#include "server/exchange.h"
#include "server/responses.h"
#include "server/static_files.h"
#include "server/work_routes.h"

namespace shadelab::server {

namespace {

/// 200 with the file, its strong ETag and caching headers, or 304 for a matching If-None-Match.
void answer_file(Exchange& ex, const std::string& url) {
    const StaticFile* file = find_static_file(url);
    if (file == nullptr) return ex.answer(problem_response(404, "no such file; the page is at /"));
    Response res{http::status::ok, 11};
    res.set(http::field::etag, file->etag);
    res.set(http::field::cache_control, file->cache_control);
    if (auto inm = ex.request().find(http::field::if_none_match);
        inm != ex.request().end() && if_none_match(inm->value(), file->etag)) {
        res.result(http::status::not_modified);
        return ex.answer(std::move(res));
    }
    res.set(http::field::content_type, file->content_type);
    res.set("X-Content-Type-Options", "nosniff");
    res.body() = std::string(file->bytes);
    ex.answer(std::move(res));
}

/// The checks of the GET image routes, in order: the URL limit (414, before anything is parsed),
/// Accept (406), the query (`scene` required, `png_compression`), the scene (422/413), the JSON
/// (400); then the POST's own path.
void image_from_url(Exchange& ex, api::Kind kind, std::string_view query) {
    const AppState& app = ex.app();
    const std::string_view target = ex.request().target();
    if (target.size() > app.config.url_limit)
        return ex.answer(problem_response(
            414, "the URL has " + std::to_string(target.size()) + " bytes, over the limit of " +
                     std::to_string(app.config.url_limit) + "; POST the JSON body to /v1/" +
                     std::string(api::kind_name(kind)) + " instead"));
    auto format = ex.image_format();
    if (!format) return;
    api::PngOptions png;
    std::optional<std::string> scene;
    if (!ex.read_query(query, true, png, &scene)) return;
    if (!scene)
        return ex.answer(problem_response(api::invalid_field(
            std::string(api::kScenePointer),
            "scene is required: the JSON body, deflated (zlib) and base64url-encoded")));
    auto text = api::decode_scene(*scene, app.config.body_limit);
    if (!text) return ex.answer(problem_response(text.error()));
    auto body = api::parse_json_strict(*text);
    if (!body) return ex.answer(problem_response(body.error()));
    if (kind == api::Kind::kFill && body->is_object()) {
        if (auto v = body->find("visualize"); v != body->end() && *v == "steps")
            return ex.answer(problem_response(api::invalid_field(
                "/visualize", "\"steps\" answers JSON, not an image: POST it to /v1/fill")));
    }
    submit_work(ex, kind, std::move(*body), png, *format, true);
}

}  // namespace

void serve_index(Exchange& ex, std::string_view) { answer_file(ex, "/"); }
void serve_static(Exchange& ex, std::string_view) { answer_file(ex, "/static/" + ex.id()); }
void run_render_png(Exchange& ex, std::string_view query) {
    image_from_url(ex, api::Kind::kRender, query);
}
void run_fill_png(Exchange& ex, std::string_view query) {
    image_from_url(ex, api::Kind::kFill, query);
}

}  // namespace shadelab::server
