#include "core/render/clip.h"

namespace shadelab::core {

namespace {

double near_distance(const ClipVertex& v) noexcept { return v.clip.z + v.clip.w; }
double far_distance(const ClipVertex& v) noexcept { return v.clip.w - v.clip.z; }

/// One Sutherland–Hodgman pass: keeps the part of `in` where distance(v) >= 0.
template <class Distance>
void clip_plane(const std::vector<ClipVertex>& in, std::vector<ClipVertex>& out,
                std::size_t attributes, Distance distance) {
    out.clear();
    const std::size_t n = in.size();
    for (std::size_t i = 0; i < n; ++i) {
        const ClipVertex& a = in[i];
        const ClipVertex& b = in[(i + 1) % n];
        const double da = distance(a);
        const double db = distance(b);
        if (da >= 0.0) out.push_back(a);
        // The edge crosses the plane strictly: add the crossing point.
        if ((da >= 0.0) != (db >= 0.0)) {
            const double t = da / (da - db);
            ClipVertex v;
            v.clip = a.clip + t * (b.clip - a.clip);
            for (std::size_t k = 0; k < attributes; ++k)
                v.attr[k] = a.attr[k] + t * (b.attr[k] - a.attr[k]);
            out.push_back(v);
        }
    }
}

}  // namespace

bool inside_near_far(const std::vector<ClipVertex>& polygon) noexcept {
    for (const ClipVertex& v : polygon)
        if (!(near_distance(v) >= 0.0 && far_distance(v) >= 0.0)) return false;
    return true;
}

void clip_near_far(std::vector<ClipVertex>& polygon, std::size_t attributes,
                   std::vector<ClipVertex>& scratch) {
    clip_plane(polygon, scratch, attributes, near_distance);
    clip_plane(scratch, polygon, attributes, far_distance);
}

}  // namespace shadelab::core
