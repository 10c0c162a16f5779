#pragma once
/// \file
/// The memory of a render, kept from one render to the next. A 200k-face scene needs ~30 MB of
/// per-render arrays (world vertices, screen vertices, projected faces, bins, each worker's depth
/// buffer), and fresh pages cost a page fault each on first touch (a fifth of such a render's
/// time), so a caller that renders repeatedly (a server worker, a benchmark) passes the same
/// arena to each render. Every slot a render reads is written by that render first: what the
/// previous render left is never read, so the bytes do not depend on the arena's history.

#include <cstddef>
#include <memory>

namespace shadelab::core {

namespace pipeline {
struct Scratch;
}

/// Scratch memory for render(): one render at a time per arena (not thread-safe).
class RenderArena {
public:
    RenderArena();
    ~RenderArena();
    RenderArena(RenderArena&&) noexcept;
    RenderArena& operator=(RenderArena&&) noexcept;

    /// Bytes of capacity held.
    [[nodiscard]] std::size_t bytes() const;
    /// Frees everything it holds.
    void release();

    /// The arrays (core/render internal).
    pipeline::Scratch& scratch() { return *scratch_; }

private:
    std::unique_ptr<pipeline::Scratch> scratch_;
};

}  // namespace shadelab::core
