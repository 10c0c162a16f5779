#pragma once
/// \file
/// Stage 5 of the renderer, the bands: each band of kBandRows rows is drawn by one worker with
/// the faces binned into it, in scene order: each face's rows are walked by the parity rule
/// (face_rows.h; the rows of the band only) and its spans shaded (span_shading.h) against the
/// band's depth buffer. Bands never share a pixel, so the bytes do not depend on which worker
/// drew which band.

#include <cstdint>
#include <vector>

#include "core/common/executor.h"
#include "core/common/run_control.h"
#include "core/image/image.h"
#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

/// Draws every band of `bins` into `image`; filled[b] / shaded[b]: band b's pixel counts.
/// per_worker: one scratch per executor worker. False when `control` asked to stop.
bool draw_bands(const Frame& frame, const World& world, const Vertices& vertices,
                const std::vector<Chunk>& chunks, const Bins& bins, RunControl& control,
                Executor& executor, std::vector<BandScratch>& per_worker, Image8& image,
                std::vector<std::int64_t>& filled, std::vector<std::int64_t>& shaded);

}  // namespace shadelab::core::pipeline
