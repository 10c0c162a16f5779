#include "server/static_files.h"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

namespace shadelab::server {

namespace {

/// Revalidate on every use: the page's URLs carry no version, so a cached copy must be checked
/// (a 304 costs one round trip) to never mix files of two server versions after an upgrade.
constexpr std::string_view kCacheControl = "no-cache";

struct Table {
    std::vector<StaticFile> files;  ///< sorted by url
};

const Table& table() {
    static const Table kTable = [] {
        Table t;
        for (const EmbeddedFile* f : static_data::files()) {
            const std::string_view url(f->url);
            t.files.push_back({url, content_type_for(url),
                               {reinterpret_cast<const char*>(f->data), f->size},
                               f->etag, kCacheControl});
        }
        std::ranges::sort(t.files, {}, &StaticFile::url);
        return t;
    }();
    return kTable;
}

}  // namespace

std::string_view content_type_for(std::string_view name) {
    static constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kTypes{{
        {".html", "text/html; charset=utf-8"},
        {".js", "text/javascript; charset=utf-8"},
        {".mjs", "text/javascript; charset=utf-8"},
        {".css", "text/css; charset=utf-8"},
        {".json", "application/json"},
        {".svg", "image/svg+xml"},
        {".png", "image/png"},
        {".ico", "image/x-icon"},
        {".txt", "text/plain; charset=utf-8"},
        {".woff2", "font/woff2"},
        {".woff", "font/woff"},
        {".ttf", "font/ttf"},
        {".webmanifest", "application/manifest+json"},
        {".map", "application/json"},
    }};
    const std::size_t slash = name.rfind('/');
    const std::string_view base = slash == std::string_view::npos ? name : name.substr(slash + 1);
    const std::size_t dot = base.rfind('.');
    if (dot == std::string_view::npos) return {};
    const std::string_view ext = base.substr(dot);
    for (const auto& [e, type] : kTypes)
        if (e == ext) return type;
    return {};
}

const StaticFile* find_static_file(std::string_view url) {
    if (url == "/") url = "/static/index.html";
    const auto& files = table().files;
    const auto it = std::ranges::lower_bound(files, url, {}, &StaticFile::url);
    return it != files.end() && it->url == url ? &*it : nullptr;
}

std::span<const StaticFile> static_files() { return table().files; }

}  // namespace shadelab::server
