#pragma once
/// \file
/// Stage 4 of the renderer, binning (llvmpipe's lp_setup/lp_scene): the drawn faces, in scene
/// order, sorted into bands of kBandRows rows by the rows each may cover, so that each band can
/// be drawn by one thread with only the faces that touch it, in the order the scene gives them
/// (the depth test keeps the earlier of two equal depths, so the order must not change).

#include <vector>

#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

/// The bins of `band_count` bands of the drawn faces of `chunks`; an indexed triangle's record
/// carries its three vertex numbers.
/// On the executor, with the same bins for any number of workers.
void bin_faces(const std::vector<Chunk>& chunks, const World& world, int band_count,
               Executor& executor, Bins& out);

}  // namespace shadelab::core::pipeline
