/// \file
/// Seed fills ("контроль связности", the lecture's "Заполнение областей").
///
/// The pixel stack is the lecture's algorithm as written: 1. push the seed; 2. while the stack is
/// not empty: 3. pop a pixel; 4. repaint it; 5. look at its neighbours; 6. push those that are
/// neither repainted nor boundary; 7. repeat. A pixel can be pushed by several neighbours before
/// it is popped; the second pop finds it already repainted and repainting it again changes
/// nothing, so it is skipped (and not counted or recorded twice).
///
/// Neighbour order (the lecture's figure "Порядок перебора соседних пикселей" is not in the text;
/// this is the classic counter-clockwise order of Rogers, "Procedural Elements for Computer
/// Graphics", starting to the right): 4-connected right, up, left, down; 8-connected right,
/// up-right, up, up-left, left, down-left, down, down-right. "Up" is y - 1 (y grows downwards).
/// Neighbours are pushed in that order, so the last one pushed (down) is the next repainted.
///
/// The span fill (A. R. Smith, "Tint Fill", SIGGRAPH 1979; Heckbert, "A Seed Fill Algorithm",
/// Graphics Gems 1990) pops a seed pixel, extends it left and right to the whole open run of its
/// row, repaints the run, then pushes one seed per open run of the rows above and below that
/// touches it (8-connected: the run widened by one pixel each side). Its stack holds runs rather
/// than pixels, so it is much smaller and each pixel is examined a bounded number of times.
///
/// Both repaint exactly the connected component of the seed among the open cells, so their pixel
/// sets are identical; only the order differs.

#include "core/raster/seed_fill.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>

namespace shadelab::core {
namespace {

constexpr std::int64_t kPollInterval = 1 << 16;

struct Step {
    int dx, dy;
};
// Counter-clockwise from the right (see the file comment); y down, so "up" is dy = -1.
constexpr std::array<Step, 4> kNeighbours4{{{1, 0}, {0, -1}, {-1, 0}, {0, 1}}};
constexpr std::array<Step, 8> kNeighbours8{
    {{1, 0}, {1, -1}, {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}, {0, 1}, {1, 1}}};

/// Checks for cancellation and reports progress every kPollInterval pixels.
class Poller {
  public:
    Poller(RunControl* control, std::int64_t total) : control_(control), total_(total) {}
    /// False when the fill must stop.
    bool tick(std::int64_t filled) {
        if (control_ == nullptr || filled < next_) return true;
        next_ = filled + kPollInterval;
        if (control_->canceled()) return false;
        // The component's size is unknown in advance; the canvas bounds it.
        // Never backwards: a caller running several fills reports its own progress too.
        const double f = static_cast<double>(filled) / static_cast<double>(total_);
        if (f > control_->progress()) control_->set_progress(f);
        return true;
    }

  private:
    RunControl* control_;
    std::int64_t total_;
    std::int64_t next_ = kPollInterval;
};

/// The open/blocked/filled cells of a RegionMask. The run operations scan 8 cells per step
/// (one 64-bit word) where they can: the span fill spends its time finding run ends.
class MaskCells {
  public:
    explicit MaskCells(RegionMask& m) : cells_(m.cells.data()) {}
    [[nodiscard]] bool open(std::uint32_t i) const { return cells_[i] == RegionMask::kOpen; }
    [[nodiscard]] bool filled(std::uint32_t i) const { return cells_[i] == RegionMask::kFilled; }
    void fill(std::uint32_t i) { cells_[i] = RegionMask::kFilled; }

    /// The first i in [x, end) that is not open, or end.
    [[nodiscard]] std::uint32_t run_end(std::uint32_t x, std::uint32_t end) const {
        while (x + 8 <= end && word(x) == kAllOpen) x += 8;
        while (x < end && cells_[x] == RegionMask::kOpen) ++x;
        return x;
    }
    /// The smallest i in [begin, x] with [i, x) all open (x itself is not looked at).
    [[nodiscard]] std::uint32_t run_begin(std::uint32_t x, std::uint32_t begin) const {
        while (x >= begin + 8 && word(x - 8) == kAllOpen) x -= 8;
        while (x > begin && cells_[x - 1] == RegionMask::kOpen) --x;
        return x;
    }
    /// The first open i in [x, end), or end.
    [[nodiscard]] std::uint32_t next_open(std::uint32_t x, std::uint32_t end) const {
        while (x + 8 <= end && !has_open(word(x))) x += 8;
        while (x < end && cells_[x] != RegionMask::kOpen) ++x;
        return x;
    }
    void fill_run(std::uint32_t x0, std::uint32_t x1) {
        std::memset(cells_ + x0, RegionMask::kFilled, x1 - x0);
    }

  private:
    static constexpr std::uint64_t kOnes = 0x0101010101010101ull;
    static constexpr std::uint64_t kAllOpen = kOnes * RegionMask::kOpen;
    [[nodiscard]] std::uint64_t word(std::uint32_t i) const {
        std::uint64_t v;
        std::memcpy(&v, cells_ + i, 8);
        return v;
    }
    /// True when some byte of v is kOpen (the classic "has zero byte" test on v ^ kAllOpen).
    static bool has_open(std::uint64_t v) {
        const std::uint64_t t = v ^ kAllOpen;
        return ((t - kOnes) & ~t & (kOnes << 7)) != 0;
    }
    std::uint8_t* cells_;
};

/// Pixels of one colour in an image, minus those already kFilled in `taken`.
class ColourCells {
  public:
    ColourCells(const Image8& image, RegionMask& taken, Rgb8 colour)
        : rgb_(image.rgb.data()), taken_(taken.cells.data()), c_(colour) {}
    [[nodiscard]] bool open(std::uint32_t i) const {
        const std::uint8_t* p = rgb_ + static_cast<std::size_t>(i) * 3;
        return taken_[i] != RegionMask::kFilled && p[0] == c_[0] && p[1] == c_[1] && p[2] == c_[2];
    }
    [[nodiscard]] bool filled(std::uint32_t i) const { return taken_[i] == RegionMask::kFilled; }
    void fill(std::uint32_t i) { taken_[i] = RegionMask::kFilled; }

    [[nodiscard]] std::uint32_t run_end(std::uint32_t x, std::uint32_t end) const {
        while (x < end && open(x)) ++x;
        return x;
    }
    [[nodiscard]] std::uint32_t run_begin(std::uint32_t x, std::uint32_t begin) const {
        while (x > begin && open(x - 1)) --x;
        return x;
    }
    [[nodiscard]] std::uint32_t next_open(std::uint32_t x, std::uint32_t end) const {
        while (x < end && !open(x)) ++x;
        return x;
    }
    void fill_run(std::uint32_t x0, std::uint32_t x1) {
        for (std::uint32_t i = x0; i < x1; ++i) taken_[i] = RegionMask::kFilled;
    }

  private:
    const std::uint8_t* rgb_;
    std::uint8_t* taken_;
    Rgb8 c_;
};

/// The fills' stack of pixel indices, in blocks that are never moved (4 Ki entries, doubling up
/// to 256 Ki = 1 MiB): a std::vector would copy its whole content at every doubling and fault in
/// twice the memory, and the lecture's pixel stack holds up to ~3 entries per pixel on open areas.
class PixelStack {
  public:
    void push(std::uint32_t v) {
        if (top_ == sizes_[block_]) {
            ++block_;
            if (block_ == blocks_.size()) add_block(std::min(sizes_.back() * 2, kMaxBlock));
            top_ = 0;
        }
        blocks_[block_][top_++] = v;
        ++size_;
    }
    std::uint32_t pop() {
        if (top_ == 0) {
            --block_;
            top_ = sizes_[block_];
        }
        --size_;
        return blocks_[block_][--top_];
    }
    [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
    [[nodiscard]] std::size_t size() const noexcept { return size_; }

    PixelStack() { add_block(kFirstBlock); }

  private:
    static constexpr std::size_t kFirstBlock = std::size_t{1} << 12;
    static constexpr std::size_t kMaxBlock = std::size_t{1} << 18;
    void add_block(std::size_t n) {
        // Default-initialized: entries are written before they are read.
        blocks_.emplace_back(new std::uint32_t[n]);
        sizes_.push_back(n);
    }
    std::vector<std::unique_ptr<std::uint32_t[]>> blocks_;
    std::vector<std::size_t> sizes_;
    std::size_t block_ = 0;
    std::size_t top_ = 0;
    std::size_t size_ = 0;
};

/// The observer calls: none on the fills' own path (no branch in their loops), virtual calls when
/// someone watches.
struct NoWatch {
    void push(std::uint32_t) const {}
    void pop(std::uint32_t) const {}
    void repaint(std::uint32_t, std::uint32_t) const {}
};
struct Watch {
    SeedFillObserver* o;
    void push(std::uint32_t p) const { o->push(p); }
    void pop(std::uint32_t p) const { o->pop(p); }
    void repaint(std::uint32_t a, std::uint32_t b) const { o->repaint(a, b); }
};

template <class Cells, std::size_t N, class W>
Result<SeedFillStats> pixel_stack(Cells cells, int w, int h, std::uint32_t seed,
                                  const std::array<Step, N>& neighbours, Poller& poll,
                                  std::vector<std::uint32_t>* order, W watch) {
    SeedFillStats stats;
    PixelStack stack;
    // 1. Push the seed.
    stack.push(seed);
    watch.push(seed);
    stats.pushes = 1;
    stats.largest_stack = 1;
    // 2. While the stack is not empty:
    while (!stack.empty()) {
        // 3. Take a pixel from the stack.
        const std::uint32_t p = stack.pop();
        watch.pop(p);
        if (cells.filled(p)) continue;  // pushed twice, already repainted
        // 4. Repaint it.
        cells.fill(p);
        watch.repaint(p, p + 1);
        ++stats.pixels;
        if (order != nullptr) order->push_back(p);
        if (!poll.tick(stats.pixels)) return fail(ErrorCode::kCanceled, "seed fill canceled");
        // 5.-6. Push the neighbours that are neither repainted nor boundary.
        const int x = static_cast<int>(p % static_cast<std::uint32_t>(w));
        const int y = static_cast<int>(p / static_cast<std::uint32_t>(w));
        for (const Step s : neighbours) {
            const int nx = x + s.dx, ny = y + s.dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            const std::uint32_t q = static_cast<std::uint32_t>(ny) * static_cast<std::uint32_t>(w) +
                                    static_cast<std::uint32_t>(nx);
            if (!cells.open(q)) continue;
            stack.push(q);
            watch.push(q);
            ++stats.pushes;
        }
        if (static_cast<std::int64_t>(stack.size()) > stats.largest_stack)
            stats.largest_stack = static_cast<std::int64_t>(stack.size());
    }
    return stats;
}

template <class Cells, class W>
Result<SeedFillStats> span_fill(Cells cells, int w, int h, std::uint32_t seed, bool eight,
                                Poller& poll, std::vector<std::uint32_t>* order, W watch) {
    SeedFillStats stats;
    const auto uw = static_cast<std::uint32_t>(w);
    PixelStack stack;
    stack.push(seed);
    watch.push(seed);
    stats.pushes = 1;
    stats.largest_stack = 1;
    const std::uint32_t widen = eight ? 1 : 0;
    while (!stack.empty()) {
        const std::uint32_t p = stack.pop();
        watch.pop(p);
        if (!cells.open(p)) continue;  // filled since it was pushed
        const std::uint32_t y = p / uw;
        const std::uint32_t row = y * uw;
        // Extend to the whole open run of this row: [xl, xr) as indices.
        const std::uint32_t xl = cells.run_begin(p, row);
        const std::uint32_t xr = cells.run_end(p + 1, row + uw);
        // Repaint it, left to right.
        cells.fill_run(xl, xr);
        watch.repaint(xl, xr);
        if (order != nullptr)
            for (std::uint32_t i = xl; i < xr; ++i) order->push_back(i);
        stats.pixels += xr - xl;
        ++stats.spans;
        if (!poll.tick(stats.pixels)) return fail(ErrorCode::kCanceled, "seed fill canceled");
        // One seed per open run touching [xl - widen, xr + widen) in the rows below and above
        // (below pushed first, so the row above is explored first, as the pixel stack does).
        const std::uint32_t lo = (xl - row) < widen ? 0 : xl - row - widen;
        const std::uint32_t hi = std::min(xr - row + widen, uw);
        for (const int dy : {1, -1}) {
            const int ny = static_cast<int>(y) + dy;
            if (ny < 0 || ny >= h) continue;
            const std::uint32_t base = static_cast<std::uint32_t>(ny) * uw;
            std::uint32_t i = cells.next_open(base + lo, base + hi);
            while (i < base + hi) {
                stack.push(i);
                watch.push(i);
                ++stats.pushes;
                i = cells.next_open(cells.run_end(i + 1, base + hi), base + hi);
            }
        }
        if (static_cast<std::int64_t>(stack.size()) > stats.largest_stack)
            stats.largest_stack = static_cast<std::int64_t>(stack.size());
    }
    return stats;
}

template <class Cells, class W>
Result<SeedFillStats> run(Cells cells, int w, int h, glm::ivec2 seed,
                          const SeedFillOptions& options, RunControl* control,
                          std::vector<std::uint32_t>* order, W watch) {
    const auto start = static_cast<std::uint32_t>(seed.y) * static_cast<std::uint32_t>(w) +
                       static_cast<std::uint32_t>(seed.x);
    if (!cells.open(start))
        return fail(ErrorCode::kInvalidArgument, "the seed is on a boundary pixel");
    Poller poll(control, std::int64_t{w} * h);
    const bool eight = options.connectivity == Connectivity::k8;
    if (options.method == SeedFillMethod::kSpan)
        return span_fill(cells, w, h, start, eight, poll, order, watch);
    return eight ? pixel_stack(cells, w, h, start, kNeighbours8, poll, order, watch)
                 : pixel_stack(cells, w, h, start, kNeighbours4, poll, order, watch);
}

template <class Cells>
Result<SeedFillStats> run(Cells cells, int w, int h, glm::ivec2 seed,
                          const SeedFillOptions& options, RunControl* control,
                          std::vector<std::uint32_t>* order, SeedFillObserver* observer) {
    if (observer != nullptr)
        return run(cells, w, h, seed, options, control, order, Watch{observer});
    return run(cells, w, h, seed, options, control, order, NoWatch{});
}

std::optional<Error> check_size(int w, int h, glm::ivec2 seed) {
    if (seed.x < 0 || seed.y < 0 || seed.x >= w || seed.y >= h)
        return Error{ErrorCode::kInvalidArgument, "the seed is outside the canvas"};
    if (std::int64_t{w} * h > std::int64_t{std::numeric_limits<std::uint32_t>::max()})
        return Error{ErrorCode::kInvalidArgument, "the canvas is too large for a seed fill"};
    return std::nullopt;
}

}  // namespace

Result<SeedFillStats> seed_fill(RegionMask& region, glm::ivec2 seed, const SeedFillOptions& options,
                                RunControl* control, std::vector<std::uint32_t>* order,
                                SeedFillObserver* observer) {
    if (auto e = check_size(region.width, region.height, seed)) return std::unexpected(*e);
    return run(MaskCells(region), region.width, region.height, seed, options, control, order,
               observer);
}

Result<SeedFillStats> seed_fill_colour(const Image8& image, RegionMask& taken, glm::ivec2 seed,
                                       const SeedFillOptions& options, RunControl* control,
                                       std::vector<std::uint32_t>* order,
                                       SeedFillObserver* observer) {
    if (auto e = check_size(image.width, image.height, seed)) return std::unexpected(*e);
    if (taken.width != image.width || taken.height != image.height)
        return fail(ErrorCode::kInvalidArgument, "the mask and the image differ in size");
    return run(ColourCells(image, taken, image.at(seed.x, seed.y)), image.width, image.height, seed,
               options, control, order, observer);
}

}  // namespace shadelab::core
