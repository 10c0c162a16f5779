#include "server/cli.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>
#include <thread>

#include "api/image_envelope.h"
#include "api/json_parse.h"
#include "api/operation.h"
#include "api/png_codec.h"
#include "api/scene_url.h"

namespace shadelab::server {

namespace {

bool read_all(const std::string& path, std::string& out) {
    if (path == "-") {
        out.assign(std::istreambuf_iterator<char>(std::cin), {});
        return true;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    out.assign(std::istreambuf_iterator<char>(in), {});
    return true;
}

bool write_all(const std::string& path, const std::string& data) {
    if (path.empty() || path == "-") {
        std::cout.write(data.data(), static_cast<std::streamsize>(data.size()));
        std::cout.flush();
        return static_cast<bool>(std::cout);
    }
    std::ofstream out(path, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    return static_cast<bool>(out);
}

int fail(const api::Problem& p) {
    std::cerr << p.to_json().dump(2) << "\n";
    return 1;
}

int run_offline(api::Kind kind, const OfflineOptions& opt, const api::Limits& limits) {
    std::string text;
    if (!read_all(opt.request_path, text)) {
        std::cerr << "shadelab: cannot read " << opt.request_path << "\n";
        return 2;
    }
    auto body = api::parse_json_strict(text);
    if (!body) return fail(body.error());
    auto task = api::prepare(kind, *body, limits);
    if (!task) return fail(task.error());

    // Run on a worker thread so that a long render can show its progress on a terminal.
    core::RunControl control;
    std::expected<api::Output, api::Problem> result = std::unexpected(api::Problem{});
    std::atomic<bool> done{false};
    std::thread worker([&] {
        result = (*task)->run(control);
        done = true;
    });
    const bool tty = isatty(STDERR_FILENO) != 0;
    while (!done) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (tty && !done)
            std::fprintf(stderr, "\r%s: %3.0f%%", std::string(api::kind_name(kind)).c_str(),
                         100.0 * control.progress());
    }
    worker.join();
    if (tty) std::fprintf(stderr, "\r\033[K");
    if (!result) return fail(result.error());

    std::string out;
    if (auto* img = std::get_if<api::ImageOutput>(&*result)) {
        auto png = api::encode_png(img->image);
        if (opt.json_envelope) {
            out = api::image_envelope(png, img->image.width, img->image.height, img->stats) +
                  "\n";
        } else {
            out.assign(png.begin(), png.end());
        }
    } else {
        out = api::output_json(*result).dump(2) + "\n";
    }
    if (!write_all(opt.output_path, out)) {
        std::cerr << "shadelab: cannot write " << opt.output_path << "\n";
        return 2;
    }
    return 0;
}

}  // namespace

void add_offline_commands(CLI::App& app, const api::Limits& limits, int& exit_code) {
    struct Entry {
        api::Kind kind;
        const char* help;
    };
    static const Entry kEntries[] = {
        {api::Kind::kRender, "Render a 3D scene (POST /v1/render body) to PNG"},
        {api::Kind::kFill, "Fill shapes or a raster (POST /v1/fill body) to PNG"},
        {api::Kind::kTransform, "Solve a rotation/transform problem (POST /v1/transform body)"},
        {api::Kind::kCheck, "Check a student's answer (POST /v1/check body)"},
        {api::Kind::kCompare, "Compare a PNG with a reference render (POST /v1/compare body)"},
    };
    // `shadelab url render REQ.json`: the GET image URL of a request, for <img src>.
    {
        struct UrlOptions {
            std::string kind, request_path, base;
        };
        auto opts = std::make_shared<UrlOptions>();
        CLI::App* sub = app.add_subcommand(
            "url", "Print the GET /v1/render.png or /v1/fill.png URL of a request, for <img src>");
        sub->add_option("kind", opts->kind, "render or fill")
            ->required()
            ->check(CLI::IsMember({"render", "fill"}));
        sub->add_option("request", opts->request_path, "request JSON file, or - for stdin")
            ->required();
        sub->add_option("--base", opts->base, "prefix, e.g. http://127.0.0.1:8080");
        sub->callback([opts, &exit_code] {
            std::string text;
            if (!read_all(opts->request_path, text)) {
                std::cerr << "shadelab: cannot read " << opts->request_path << "\n";
                exit_code = 2;
                return;
            }
            auto body = api::parse_json_strict(text);
            if (!body) {
                exit_code = fail(body.error());
                return;
            }
            // Compact text: the shortest URL; the ETag is of the parsed body either way.
            std::cout << opts->base << "/v1/" << opts->kind
                      << ".png?scene=" << api::encode_scene(body->dump()) << "\n";
            exit_code = 0;
        });
    }
    for (const Entry& e : kEntries) {
        auto opts = std::make_shared<OfflineOptions>();
        CLI::App* sub = app.add_subcommand(std::string(api::kind_name(e.kind)), e.help);
        sub->add_option("request", opts->request_path, "request JSON file, or - for stdin")
            ->required();
        sub->add_option("-o,--output", opts->output_path, "output file (default: stdout)");
        sub->add_flag("--json", opts->json_envelope,
                      "images as the JSON envelope {png_base64,width,height,stats}");
        const api::Kind kind = e.kind;
        sub->callback([opts, kind, &limits, &exit_code] {
            exit_code = run_offline(kind, *opts, limits);
        });
    }
}

}  // namespace shadelab::server
