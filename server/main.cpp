// The `shadelab` binary: `shadelab serve` runs the HTTP service; `shadelab fill|render|
// transform|check|compare REQUEST.json` run one request offline.
#include <cstdlib>
#include <iostream>
#include <string_view>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "api/operation.h"
#include "server/cli.h"
#include "server/config.h"
#include "server/events.h"
#include "server/server.h"

namespace {

/// Keeps freed memory of up to request size in the allocator instead of returning it to the
/// kernel after every request. glibc's defaults map each block over 128 KiB (zlib's deflate
/// state, an image) anew and trim the workers' arenas after each free: per request that was an
/// mmap, a munmap with a TLB shootdown across threads, and page faults to zero the pages again,
/// over half of a 64x64 fill's server time (perf). Blocks over 16 MiB (large images) are still
/// mapped and unmapped, so a burst of large renders does not stay resident. An operator's
/// GLIBC_TUNABLES for malloc wins.
void tune_allocator() {
#if defined(__GLIBC__)
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables != nullptr &&
        std::string_view(tunables).find("glibc.malloc.") != std::string_view::npos)
        return;
    mallopt(M_MMAP_THRESHOLD, 16 << 20);
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
}

int serve(shadelab::server::ServerConfig config) {
    using shadelab::server::Server;
    tune_allocator();
    Server::block_shutdown_signals();
    Server server(std::move(config));
    // One line before any access-log line: scripts read the port from it (`--port 0`).
    auto announce = [&server](std::uint16_t port) {
        const nlohmann::ordered_json line = {
            {"event", "listening"},
            {"address", server.host()},
            {"port", port},
            {"version", std::string(shadelab::api::renderer_version())}};
        shadelab::server::print_event(line);
    };
    try {
        server.start(announce);
    } catch (const std::exception& e) {
        std::cerr << "shadelab: cannot listen on " << server.host() << ": " << e.what() << "\n";
        return 1;
    }
    const int code = server.run_until_signal();
    // Results of embedded jobs that no client fetched during the drain's linger are lost here.
    shadelab::server::print_event(
        {{"event", "stopped"}, {"unfetched", server.state().jobs->unfetched()}});
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"shadelab: the lecture's shading, filling and rotation problems as a service"};
    app.set_version_flag("--version", std::string(shadelab::api::renderer_version()));
    app.require_subcommand(1);
    shadelab::api::Limits limits;
    int exit_code = 0;

    shadelab::server::ServerConfig config;
    CLI::App* serve_command = app.add_subcommand("serve", "Run the HTTP service");
    shadelab::server::add_server_options(*serve_command, config);
    serve_command->callback([&] { exit_code = serve(config); });

    shadelab::server::add_offline_commands(app, limits, exit_code);
    CLI11_PARSE(app, argc, argv);
    return exit_code;
}
