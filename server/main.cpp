// The `shadelab` binary: `shadelab serve` runs the HTTP service; `shadelab fill|render|
// transform|check|compare REQUEST.json` run one request offline.
#include <CLI/CLI.hpp>

#include "api/operation.h"
#include "server/cli.h"

int main(int argc, char** argv) {
    CLI::App app{"shadelab: the lecture's shading, filling and rotation problems as a service"};
    app.set_version_flag("--version", std::string(shadelab::api::renderer_version()));
    app.require_subcommand(1);
    shadelab::api::Limits limits;
    int exit_code = 0;
    shadelab::server::add_offline_commands(app, limits, exit_code);
    CLI11_PARSE(app, argc, argv);
    return exit_code;
}
