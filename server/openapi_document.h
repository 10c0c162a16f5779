#pragma once
/// \file
/// The OpenAPI 3.1 document (server/openapi.json), embedded into the binary at build time and
/// served at GET /openapi.json.

#include <string_view>

namespace shadelab::server {

/// The document's text, exactly the bytes of server/openapi.json.
std::string_view openapi_document();

}  // namespace shadelab::server
