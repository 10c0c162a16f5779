#pragma once
/// \file
/// The static files compiled into the binary (server/static_assets.cmake): the playground page of
/// web/ (web/files.cmake lists them) and KaTeX from Debian's libjs-katex. Served by GET / and
/// GET /static/{path}; nothing is read from the file system or fetched at run time.

#include <cstddef>
#include <span>
#include <string_view>

namespace shadelab::server {

/// One embedded file, as the generated sources define it (constant-initialized: no start-up cost
/// and no initialization order to care about).
struct EmbeddedFile {
    const char* url;            ///< the path it is served at, "/static/index.html"
    const unsigned char* data;  ///< the file's bytes (followed by a NUL not counted in `size`)
    std::size_t size;
    const char* etag;           ///< quoted strong ETag: 128 bits of the SHA-256 of the bytes
};

namespace static_data {
/// Every embedded file, in the order of the manifests (generated).
std::span<const EmbeddedFile* const> files();
}  // namespace static_data

/// What the static routes serve for one path.
struct StaticFile {
    std::string_view url;
    std::string_view content_type;
    std::string_view bytes;
    std::string_view etag;
    std::string_view cache_control;
};

/// The file served at `url` ("/" is /static/index.html), or nullptr. `url` is the path alone,
/// without a query.
const StaticFile* find_static_file(std::string_view url);

/// Every served file (for tests and documentation).
std::span<const StaticFile> static_files();

/// The Content-Type of a file name by its extension; empty when the extension is not one the
/// server knows (a test keeps every embedded file known).
std::string_view content_type_for(std::string_view name);

}  // namespace shadelab::server
