#pragma once
/// \file
/// Stage 3 of the renderer, the face stage: each face of the world, in chunks of kChunkFaces,
/// is clipped against the near and far planes in clip space (cut, not dropped: clip.h), divided
/// by w and mapped to pixels; back faces (clockwise in NDC, y up) are dropped when culling;
/// degenerate faces (Newell vector zero) are skipped. Flat shading lights each drawn face once,
/// at its centroid (the mean of its vertices) with its unit Newell normal, as the lecture's flat
/// method does; Gouraud lights here the corners that have no normal of their own (with the face
/// normal). Seed fill (`FaceFill::kSeed`) computes each face's coverage here (face_seed_fill.h).
///
/// An indexed face whose vertices are all inside near/far and lit per vertex keeps pointing at
/// the world's vertices (no copy); the others get their own vertices in the chunk's arena.

#include <vector>

#include "core/common/executor.h"
#include "core/common/run_control.h"
#include "core/render/pipeline.h"

namespace shadelab::core::pipeline {

/// Fills chunks[c] for every chunk of faces (kChunkFaces faces of one object), each with its
/// drawn faces in scene order and its counts; under Phong shading, face_normal[f] for each drawn
/// face f (sized here); under Gouraud shading, drawn_vertex[v] = 1 for each vertex of a kept
/// indexed face (the bands read those vertices' colours). per_worker: one scratch per executor
/// worker (sized here). False when `control` asked to stop.
bool face_stage(const Frame& frame, const World& world, const Vertices& vertices,
                RunControl& control, Executor& executor, std::vector<Chunk>& chunks,
                std::vector<FaceScratch>& per_worker, std::vector<glm::dvec3>& face_normal,
                std::uint8_t* drawn_vertex);

}  // namespace shadelab::core::pipeline
