#pragma once
/// \file
/// The pixel loops of span shading, written once over a lane type L (core/shading/lanes.h) and
/// instantiated for one lane (the reference), two lanes (span_shading.cpp) and four lanes
/// (render_avx2.cpp). For each group of L::kWidth pixels of the span [x0, x1) of a row:
///
///   s = clamp((i + 0.5 − xl) · inv_width, 0, 1)   the span parameter at the pixel centre
///   z = zl + s · dz                               the interpolated depth
///   nearer = z < depth[i]                          (lanes at or past x1 never are)
///
/// and the pixels that are nearer get their depth and a colour: the face's (flat), the
/// interpolated intensities (Gouraud) or the illumination model at the interpolated position
/// and renormalized normal (Phong), quantized as core::quantize does; Phong's two- and four-lane
/// loops light the pixels that passed from a queue, in full groups (phong_span_queued). Include
/// lanes.h first.

#include <array>
#include <cstdint>
#include <limits>

#include "core/image/image.h"
#include "core/render/clip.h"
#include "core/shading/illumination.h"

namespace shadelab::core::pipeline {

/// q(v, gamma) per lane (pipeline.h's q: gamma 1 inlined, else core::quantize).
template <class L>
[[gnu::always_inline]] inline std::array<int, L::kWidth> quantize_lanes(L v, double gamma) {
    if (gamma != 1.0) {
        std::array<int, L::kWidth> out;
        for (int k = 0; k < L::kWidth; ++k) out[static_cast<std::size_t>(k)] = quantize(get(v, k), gamma);
        return out;
    }
    // 0 where !(v > 0), 255 where v >= 1, else the truncation of 255·v + 0.5.
    const L zero = 0.0;
    const L top = select(greater_equal(v, 1.0), L(255.0), 255.0 * v + 0.5);
    return truncate(select(less(zero, v), top, zero));
}

/// Writes the lanes k < count set in `nearer` of the group at pixel i: depth z, colour c.
/// Returns the pixels written.
template <class L>
[[gnu::always_inline]] inline std::int64_t store_lanes(const SpanRow& row, int i, int nearer, L z,
                                                       const LaneVec3<L>& c) {
    std::array<std::array<int, L::kWidth>, 3> q;
    for (int j = 0; j < 3; ++j) q[static_cast<std::size_t>(j)] = quantize_lanes(c[j], row.gamma);
    double zs[L::kWidth];
    z.store(zs);
    std::int64_t shaded = 0;
    for (int k = 0; k < L::kWidth && i + k < row.x1; ++k) {
        if ((nearer & (1 << k)) == 0) continue;
        const auto lane = static_cast<std::size_t>(k);
        row.depth[i + k] = zs[k];
        ++shaded;
        std::uint8_t* px = row.rgb + static_cast<std::size_t>(i + k) * 3;
        px[0] = static_cast<std::uint8_t>(q[0][lane]);
        px[1] = static_cast<std::uint8_t>(q[1][lane]);
        px[2] = static_cast<std::uint8_t>(q[2][lane]);
    }
    return shaded;
}

/// The loop every shading shares: the span parameter, depth and depth test of each group of
/// pixels, then pixels(i, nearer, s, z) for a group with a nearer pixel. Returns the pixels
/// written (the sum of what `pixels` returns).
template <class L, class Pixels>
[[gnu::always_inline]] inline std::int64_t for_each_group(const SpanRow& row, Pixels&& pixels) {
    const L zero = 0.0, one = 1.0, step = static_cast<double>(L::kWidth);
    std::int64_t shaded = 0;
    // The pixel centres i + k + 0.5, stepped by kWidth: every value is exact (|i| < 2^52).
    L centre = L::iota(row.x0) + 0.5;
    for (int i = row.x0; i < row.x1; i += L::kWidth, centre = centre + step) {
        const L t = (centre - row.xl) * row.inv_width;
        const L s = select(less(t, zero), zero, select(less(one, t), one, t));  // std::clamp
        const L z = row.zl + s * row.dz;
        const int nearer = bits(less(z, L::load_depth(row.depth + i, row.x1 - i)));
        if (nearer == 0) continue;
        shaded += pixels(i, nearer, s, z);
    }
    return shaded;
}

/// Flat: every pixel the face's colour.
template <class L>
[[gnu::always_inline]] inline std::int64_t flat_span(const SpanRow& row, Rgb8 colour) {
    return for_each_group<L>(row, [&](int i, int nearer, L, L z) {
        double zs[L::kWidth];
        z.store(zs);
        std::int64_t shaded = 0;
        for (int k = 0; k < L::kWidth && i + k < row.x1; ++k) {
            if ((nearer & (1 << k)) == 0) continue;
            row.depth[i + k] = zs[k];
            ++shaded;
            std::uint8_t* px = row.rgb + static_cast<std::size_t>(i + k) * 3;
            px[0] = colour[0];
            px[1] = colour[1];
            px[2] = colour[2];
        }
        return shaded;
    });
}

/// Gouraud: the intensities a + s·da (al: at the left crossing, da = ar − al).
template <class L>
[[gnu::always_inline]] inline std::int64_t gouraud_span(const SpanRow& row,
                                                        const std::array<double, kMaxAttributes>& al,
                                                        const std::array<double, kMaxAttributes>& da) {
    return for_each_group<L>(row, [&](int i, int nearer, L s, L z) {
        const LaneVec3<L> c{al[0] + s * da[0], al[1] + s * da[1], al[2] + s * da[2]};
        return store_lanes(row, i, nearer, z, c);
    });
}

/// The interpolated normal n renormalized (normalized_or_zero); returns the lanes where that is
/// zero (phong_normal takes the face normal there).
template <class L>
[[gnu::always_inline]] inline auto renormalize(LaneVec3<L>& n) {
    const L zero = 0.0;
    const L infinity = std::numeric_limits<double>::infinity();
    const L len2 = dot(n, n);
    const auto usable = mask_and(less(zero, len2), less(len2, infinity));
    const L inv = 1.0 / sqrt(len2);
    for (int j = 0; j < 3; ++j) n[j] = n[j] * inv;
    // The selects only where a lane is not a plain unit normal (rare).
    if (bits(usable) != L::kAll)
        for (int j = 0; j < 3; ++j) n[j] = select(usable, n[j], zero);
    return mask_and(mask_and(equal(n[0], zero), equal(n[1], zero)), equal(n[2], zero));
}

/// Phong's normal of a group: the interpolated normal n renormalized, the face normal f where
/// that is zero.
template <class L>
[[gnu::always_inline]] inline void phong_normal(LaneVec3<L>& n, const LaneVec3<L>& f) {
    const auto null = renormalize(n);
    if (bits(null) != 0)
        for (int j = 0; j < 3; ++j) n[j] = select(null, f[j], n[j]);
}

/// Phong's interpolated position a[0..2] + s·da[0..2] and normal a[3..5] + s·da[3..5] of a
/// group (before phong_normal).
template <class L>
[[gnu::always_inline]] inline void phong_interpolate(const std::array<double, kMaxAttributes>& al,
                                                     const std::array<double, kMaxAttributes>& da,
                                                     L s, LaneVec3<L>& p, LaneVec3<L>& n) {
    p = LaneVec3<L>{al[0] + s * da[0], al[1] + s * da[1], al[2] + s * da[2]};
    n = LaneVec3<L>{al[3] + s * da[3], al[4] + s * da[4], al[5] + s * da[5]};
}

/// Phong's surface point of a group: phong_interpolate, then phong_normal.
template <class L>
[[gnu::always_inline]] inline void phong_point(const std::array<double, kMaxAttributes>& al,
                                               const std::array<double, kMaxAttributes>& da, L s,
                                               const glm::dvec3& face_normal, LaneVec3<L>& p,
                                               LaneVec3<L>& n) {
    phong_interpolate(al, da, s, p, n);
    phong_normal(n, LaneVec3<L>{L(face_normal[0]), L(face_normal[1]), L(face_normal[2])});
}

/// Phong: the model at phong_point, each pixel lit as its group passes the depth test (the
/// reference loop, one lane).
template <class L>
[[gnu::always_inline]] inline std::int64_t phong_span(const SpanRow& row,
                                                      const std::array<double, kMaxAttributes>& al,
                                                      const std::array<double, kMaxAttributes>& da,
                                                      const IlluminationKernel& kernel,
                                                      const glm::dvec3& face_normal) {
    return for_each_group<L>(row, [&](int i, int nearer, L s, L z) {
        LaneVec3<L> p, n;
        phong_point(al, da, s, face_normal, p, n);
        return store_lanes(row, i, nearer, z, kernel.shade(p, n));
    });
}

/// Renormalizes the queued normals (phong_normal) and lights the queued pixels, L::kWidth at a
/// time (the lanes past the last entry are computed and dropped), and writes their colours in
/// queue order. Empties the queue.
template <class L>
[[gnu::always_inline]] inline void phong_flush(PhongQueue& q) {
    for (int i = 0; i < q.count; i += L::kWidth) {
        const LaneVec3<L> p{L::load(q.p[0] + i), L::load(q.p[1] + i), L::load(q.p[2] + i)};
        LaneVec3<L> n{L::load(q.n[0] + i), L::load(q.n[1] + i), L::load(q.n[2] + i)};
        const auto null = renormalize(n);
        if (bits(null) != 0) {  // rare: the face normals of the group's entries, from the runs
            double f[3][L::kWidth];
            int r = 0;
            for (int k = 0; k < L::kWidth; ++k) {
                while (r + 1 < q.faces && q.face_first[r + 1] <= i + k) ++r;
                for (int j = 0; j < 3; ++j) f[j][k] = q.face[r][j];
            }
            for (int j = 0; j < 3; ++j) n[j] = select(null, L::load(f[j]), n[j]);
        }
        const LaneVec3<L> c = q.kernel->shade(p, n);
        std::array<std::array<int, L::kWidth>, 3> b;
        for (int j = 0; j < 3; ++j) b[static_cast<std::size_t>(j)] = quantize_lanes(c[j], q.gamma);
        for (int k = 0; k < L::kWidth && i + k < q.count; ++k) {
            const auto lane = static_cast<std::size_t>(k);
            std::uint8_t* px = q.pixel[i + k];
            px[0] = static_cast<std::uint8_t>(b[0][lane]);
            px[1] = static_cast<std::uint8_t>(b[1][lane]);
            px[2] = static_cast<std::uint8_t>(b[2][lane]);
        }
    }
    q.clear();
}

/// phong_flush, out of line (the queued loops call it once in kCapacity pixels; inlined, its body
/// would crowd the per-group loop). Internal linkage: each source file keeps the copy compiled
/// with its own flags.
template <class L>
[[gnu::noinline]] static void phong_flush_queue(PhongQueue& q) {
    phong_flush<L>(q);
}

/// Phong on two or four lanes: each group's depth test and depths as phong_span's, its nearer
/// pixels' interpolated points queued (phong_interpolate, with the face normal), renormalized
/// and lit by phong_flush (on Flush lanes) when the queue is full, when a face of another
/// material comes, and at the end of the band (FaceShader::end_band). Gives phong_span's
/// bytes: the same operations per pixel, the colours written in the same order.
template <class L, class Flush = L>
[[gnu::always_inline]] inline std::int64_t phong_span_queued(
    const SpanRow& row, const std::array<double, kMaxAttributes>& al,
    const std::array<double, kMaxAttributes>& da, const IlluminationKernel& kernel,
    const glm::dvec3& face_normal, PhongQueue& q) {
    static_assert(L::kWidth <= PhongQueue::kSlack);
    if (q.kernel != &kernel) {
        if (q.count != 0) phong_flush_queue<Flush>(q);
        q.kernel = &kernel;
    }
    q.gamma = row.gamma;
    q.start_face(face_normal);
    return for_each_group<L>(row, [&](int i, int nearer, L s, L z) {
        LaneVec3<L> p, n;
        phong_interpolate(al, da, s, p, n);
        if (q.count > PhongQueue::kCapacity - L::kWidth) {
            phong_flush_queue<Flush>(q);
            q.start_face(face_normal);
        }
        // The group stored whole at the queue's end, then its nearer lanes moved down over the
        // others (lane k to slot m <= k, in order).
        const int c = q.count;
        for (int j = 0; j < 3; ++j) {
            p[j].store(q.p[j] + c);
            n[j].store(q.n[j] + c);
        }
        if (nearer == L::kAll) {  // every lane nearer (so inside the span): nothing moves
            z.store(row.depth + i);
            for (int k = 0; k < L::kWidth; ++k)
                q.pixel[c + k] = row.rgb + static_cast<std::size_t>(i + k) * 3;
            q.count = c + L::kWidth;
            return static_cast<std::int64_t>(L::kWidth);
        }
        double zs[L::kWidth];
        z.store(zs);
        int m = 0;
        for (int k = 0; k < L::kWidth && i + k < row.x1; ++k) {
            if ((nearer & (1 << k)) == 0) continue;
            row.depth[i + k] = zs[k];
            if (m != k)
                for (int j = 0; j < 3; ++j) {
                    q.p[j][c + m] = q.p[j][c + k];
                    q.n[j][c + m] = q.n[j][c + k];
                }
            q.pixel[c + m] = row.rgb + static_cast<std::size_t>(i + k) * 3;
            ++m;
        }
        q.count = c + m;
        return static_cast<std::int64_t>(m);
    });
}

}  // namespace shadelab::core::pipeline
