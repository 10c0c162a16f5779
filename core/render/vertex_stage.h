#pragma once
/// \file
/// Stage 2 of the renderer, the vertex stage: every world vertex to clip space (GLM's lookAt and
/// perspective or ortho), the near/far test (-w <= z <= w), and for the vertices inside the
/// divide by w and the viewport (x right, y down, in pixels; z in NDC) with the first pixel row
/// at or below each vertex. Gouraud's vertex intensities follow the face stage: only the vertices
/// of the faces it keeps are lit (back faces' vertices, half of a closed mesh's, are not); the
/// corners of the faces with their own vertices (cut, or lit with the face normal) are lit
/// there.

#include "core/common/executor.h"
#include "core/common/run_control.h"
#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

/// Fills `out` for every vertex of `world`. False when `control` asked to stop.
bool vertex_stage(const Frame& frame, const World& world, RunControl& control, Executor& executor,
                  Vertices& out);

/// Gouraud: out.color[v] for every vertex v the face stage marked in out.drawn, with its
/// object's material. False when `control` asked to stop.
bool light_drawn_vertices(const Frame& frame, const World& world, RunControl& control,
                          Executor& executor, Vertices& out);

}  // namespace shadelab::core::pipeline
