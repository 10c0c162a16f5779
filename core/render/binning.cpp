#include "core/render/binning.h"

#include <algorithm>

#include "core/render/renderer.h"

namespace shadelab::core::pipeline {

void bin_faces(const std::vector<Chunk>& chunks, const World& world, int band_count,
               Executor& executor, Bins& out) {
    // Count each chunk's faces per band (in parallel), give each (chunk, band) its slots from
    // the counts (band by band, chunk by chunk within a band: scene order), then place each
    // chunk's faces (in parallel; each writes only its own slots).
    const std::size_t bands = static_cast<std::size_t>(band_count);
    std::vector<std::uint32_t>& at = out.chunk_band;
    at.assign(chunks.size() * bands, 0);
    const auto count = [&](std::size_t c, std::size_t) {
        std::uint32_t* n = at.data() + c * bands;
        for (const ScreenFace& face : chunks[c].faces) {
            if (face.row_lo >= face.row_hi) continue;
            for (int b = face.row_lo / kBandRows; b <= (face.row_hi - 1) / kBandRows; ++b)
                ++n[b];
        }
    };
    executor.parallel_for(chunks.size(), count);
    std::vector<std::uint32_t>& start = out.start;
    start.assign(bands + 1, 0);
    std::uint32_t next = 0;
    for (std::size_t b = 0; b < bands; ++b) {
        start[b] = next;
        for (std::size_t c = 0; c < chunks.size(); ++c) {
            const std::uint32_t n = at[c * bands + b];
            at[c * bands + b] = next;
            next += n;
        }
    }
    start[bands] = next;
    out.bins.resize(next);
    const auto place = [&](std::size_t c, std::size_t) {
        std::uint32_t* fill_at = at.data() + c * bands;
        for (const ScreenFace& face : chunks[c].faces) {
            if (face.row_lo >= face.row_hi) continue;
            BinEntry entry;
            entry.face = &face;
            if (face.count == 3 && face.chunk == ScreenFace::kIndexed)
                for (int k = 0; k < 3; ++k) entry.v[k] = world.indices[face.first + k];
            for (int b = face.row_lo / kBandRows; b <= (face.row_hi - 1) / kBandRows; ++b)
                out.bins[fill_at[b]++] = entry;
        }
    };
    executor.parallel_for(chunks.size(), place);
}

}  // namespace shadelab::core::pipeline
