#include "core/render/binning.h"

#include "core/render/renderer.h"

namespace shadelab::core::pipeline {

void bin_faces(const std::vector<Chunk>& chunks, const World& world, int band_count, Bins& out) {
    // Count each band's faces, then place them: chunk by chunk is scene order.
    std::vector<std::uint32_t>& start = out.start;
    start.assign(static_cast<std::size_t>(band_count) + 1, 0);
    for (const Chunk& c : chunks)
        for (const ScreenFace& face : c.faces) {
            if (face.row_lo >= face.row_hi) continue;
            for (int b = face.row_lo / kBandRows; b <= (face.row_hi - 1) / kBandRows; ++b)
                ++start[static_cast<std::size_t>(b) + 1];
        }
    for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
    out.bins.resize(start.back());
    std::vector<std::uint32_t> fill_at(start.begin(), start.end() - 1);
    for (const Chunk& c : chunks)
        for (const ScreenFace& face : c.faces) {
            if (face.row_lo >= face.row_hi) continue;
            BinEntry entry;
            entry.face = &face;
            if (face.count == 3 && face.chunk == ScreenFace::kIndexed)
                for (int k = 0; k < 3; ++k) entry.v[k] = world.indices[face.first + k];
            for (int b = face.row_lo / kBandRows; b <= (face.row_hi - 1) / kBandRows; ++b)
                out.bins[fill_at[static_cast<std::size_t>(b)]++] = entry;
        }
}

}  // namespace shadelab::core::pipeline
