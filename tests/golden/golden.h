#pragma once
/// \file
/// The one golden-image helper of the test suite. A golden image is a committed PNG beside the
/// request that makes it (examples/<area>/<name>.png, the pictures the READMEs show); the
/// service is deterministic, so the comparison is exact: every channel of every pixel.
///
/// On a failure the actual image and a difference image are written to
/// <build>/golden/<area>/<name>_actual.png and <name>_diff.png. Goldens are regenerated only by
/// `scripts/update-goldens.sh` (which runs the golden tests with SHADELAB_UPDATE_GOLDENS=1), in
/// a commit of their own.

#include <filesystem>
#include <string>

#include "api/operation.h"
#include "core/image/image.h"

namespace shadelab::golden {

/// examples/<area>/ in the source tree.
std::filesystem::path examples_dir(const std::string& area);

/// Runs examples/<area>/<name>.json through api::prepare + Task::run as `kind`, the path of the
/// HTTP routes; records a test failure and returns an empty image when it does not succeed.
core::Image8 run_example(api::Kind kind, const std::string& area, const std::string& name);

/// Compares `actual` with examples/<area>/<name>.png, pixel for pixel; with
/// SHADELAB_UPDATE_GOLDENS=1 rewrites the PNG instead (api::encode_png's default options, the
/// bytes the service answers) and skips the test.
void expect_golden(const std::string& area, const std::string& name, const core::Image8& actual);

}  // namespace shadelab::golden
