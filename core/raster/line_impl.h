#pragma once
/// \file
/// Template definitions for line.h (included from it; not a public header).

#include <algorithm>
#include <cstdint>

namespace shadelab::core::line_detail {

// 2k·|d| + n can exceed 64 bits for vertices ~2^31 apart; GCC's 128-bit integer keeps it exact.
__extension__ typedef __int128 Int128;

/// A line in major/minor form: major(k) = m0 + sm·k, minor(k) = n0 + sn·offset(k).
struct Axes {
    bool x_major;
    std::int64_t m0, n0;                  // start on the major / minor axis
    int sm, sn;                           // step signs
    std::int64_t steps;                   // n = max(|dx|, |dy|)
    std::int64_t dminor;                  // |d_minor|
    std::int64_t major_size, minor_size;  // canvas extent along each axis

    /// floor((2k|d| + n) / (2n)): the minor offset of step k, rounded half up.
    [[nodiscard]] std::int64_t offset(std::int64_t k) const {
        if (steps == 0) return 0;
        const Int128 num = Int128{2} * k * dminor + steps;
        return static_cast<std::int64_t>(num / (Int128{2} * steps));
    }
    [[nodiscard]] std::int64_t major(std::int64_t k) const { return m0 + sm * k; }
    [[nodiscard]] std::int64_t minor_at(std::int64_t off) const { return n0 + sn * off; }
};

inline Axes make_axes(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by, int width,
                      int height) {
    const std::int64_t dx = bx - ax, dy = by - ay;
    const std::int64_t adx = dx < 0 ? -dx : dx, ady = dy < 0 ? -dy : dy;
    Axes l{};
    l.x_major = adx >= ady;
    if (l.x_major) {
        l = Axes{true, ax, ay, dx < 0 ? -1 : 1, dy < 0 ? -1 : 1, adx, ady, width, height};
    } else {
        l = Axes{false, ay, ax, dy < 0 ? -1 : 1, dx < 0 ? -1 : 1, ady, adx, height, width};
    }
    return l;
}

/// The k range [lo, hi] (within [0, steps]) where major(k) is in [0, major_size); empty: lo > hi.
inline void major_range(const Axes& l, std::int64_t& lo, std::int64_t& hi) {
    if (l.sm > 0) {
        lo = -l.m0;
        hi = l.major_size - 1 - l.m0;
    } else {
        lo = l.m0 - (l.major_size - 1);
        hi = l.m0;
    }
    lo = std::max<std::int64_t>(lo, 0);
    hi = std::min<std::int64_t>(hi, l.steps);
}

/// Narrows [lo, hi] to the k whose minor offset keeps minor(k) within [0, minor_size), widened by
/// `slack` offsets (the 4-connected corner pixels sit one offset before the next step).
inline void minor_range(const Axes& l, std::int64_t& lo, std::int64_t& hi) {
    // Offsets allowed: minor(off) in [0, minor_size).
    std::int64_t off_lo, off_hi;
    if (l.sn > 0) {
        off_lo = -l.n0;
        off_hi = l.minor_size - 1 - l.n0;
    } else {
        off_lo = l.n0 - (l.minor_size - 1);
        off_hi = l.n0;
    }
    // offset(k) is non-decreasing: first k with offset >= off_lo, last k with offset <= off_hi.
    std::int64_t a = lo, b = hi + 1;
    while (a < b) {
        const std::int64_t mid = a + (b - a) / 2;
        if (l.offset(mid) >= off_lo)
            b = mid;
        else
            a = mid + 1;
    }
    const std::int64_t first = a;
    a = lo - 1;
    b = hi;
    while (a < b) {
        const std::int64_t mid = b - (b - a) / 2;
        if (l.offset(mid) <= off_hi)
            a = mid;
        else
            b = mid - 1;
    }
    lo = first;
    hi = a;
}

}  // namespace shadelab::core::line_detail

namespace shadelab::core {

template <class Plot>
void for_each_line_pixel(Pixel64 a, Pixel64 b, Connectivity conn, int width, int height,
                         Plot&& plot) {
    using namespace line_detail;
    if (width <= 0 || height <= 0) return;
    const Axes l = make_axes(a.x, a.y, b.x, b.y, width, height);
    auto emit = [&](std::int64_t major, std::int64_t minor) {
        const std::int64_t x = l.x_major ? major : minor;
        const std::int64_t y = l.x_major ? minor : major;
        if (x >= 0 && y >= 0 && x < width && y < height)
            plot(static_cast<int>(x), static_cast<int>(y));
    };
    // The k range whose pixel (major(k), minor(k)) is on the canvas.
    std::int64_t lo, hi;
    major_range(l, lo, hi);
    if (conn == Connectivity::k4) {
        // A corner pixel (major(k+1), offset(k)) can be on the canvas when pixel k+1 is not
        // (its minor is one offset back) or pixel k is not (its major is one step on): widen by
        // one step each side and let emit() clip.
        lo = std::max<std::int64_t>(lo - 1, 0);
        hi = std::min<std::int64_t>(hi + 1, l.steps);
    }
    if (lo > hi) return;
    std::int64_t mlo = lo, mhi = hi;
    minor_range(l, mlo, mhi);
    if (conn == Connectivity::k4) {
        mlo = std::max<std::int64_t>(mlo - 1, lo);
        mhi = std::min<std::int64_t>(mhi + 1, hi);
    }
    if (mlo > mhi) return;
    std::int64_t off = l.offset(mlo);
    for (std::int64_t k = mlo; k <= mhi; ++k) {
        emit(l.major(k), l.minor_at(off));
        if (k == l.steps) break;
        const std::int64_t next = l.offset(k + 1);
        // Diagonal step: the 4-connected line goes along the major axis first.
        if (conn == Connectivity::k4 && next != off) emit(l.major(k + 1), l.minor_at(off));
        off = next;
    }
}

}  // namespace shadelab::core
