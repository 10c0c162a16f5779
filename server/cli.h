#pragma once
/// \file
/// The offline commands of the `shadelab` binary: the same JSON as the HTTP bodies, read from a
/// file (or `-` for stdin), run in this process, written as PNG or JSON.

#include <string>

#include <CLI/CLI.hpp>

#include "api/limits.h"

namespace shadelab::server {

/// Options of one offline command.
struct OfflineOptions {
    std::string request_path;  ///< "-" reads standard input
    std::string output_path;   ///< "" or "-" writes standard output
    bool json_envelope = false;  ///< images as {"png_base64",...} instead of PNG bytes
};

/// Adds `render`, `fill`, `transform`, `check` and `compare` subcommands to `app`. Each runs
/// and sets `exit_code` (0 ok, 1 the request was refused: the problem is printed on stderr).
void add_offline_commands(CLI::App& app, const api::Limits& limits, int& exit_code);

}  // namespace shadelab::server
