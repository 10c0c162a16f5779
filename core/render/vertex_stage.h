#pragma once
/// \file
/// Stage 2 of the renderer, the vertex stage: every world vertex to clip space (GLM's lookAt and
/// perspective or ortho), the near/far test (-w <= z <= w), and for the vertices inside the
/// divide by w and the viewport (x right, y down, in pixels; z in NDC) with the first pixel row
/// at or below each vertex. Gouraud lights its vertices here (those with a normal of their own;
/// the others are lit per face, with the face normal, in the face stage).

#include "core/common/executor.h"
#include "core/common/run_control.h"
#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

/// Fills `out` for every vertex of `world`. False when `control` asked to stop.
bool vertex_stage(const Frame& frame, const World& world, RunControl& control, Executor& executor,
                  Vertices& out);

}  // namespace shadelab::core::pipeline
