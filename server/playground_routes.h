#pragma once
/// \file
/// The playground's routes: the page and KaTeX compiled into the binary (GET /, GET
/// /static/{path}; server/static_files.h), and the images of a request carried in the URL for a
/// plain <img> (GET /v1/render.png, GET /v1/fill.png; the scheme is api/scene_url.h's).

#include <string_view>

namespace shadelab::server {

class Exchange;

void serve_index(Exchange& ex, std::string_view query);   ///< GET /
void serve_static(Exchange& ex, std::string_view query);  ///< GET /static/{path}
void run_render_png(Exchange& ex, std::string_view query);  ///< GET /v1/render.png?scene=S
void run_fill_png(Exchange& ex, std::string_view query);    ///< GET /v1/fill.png?scene=S

}  // namespace shadelab::server
