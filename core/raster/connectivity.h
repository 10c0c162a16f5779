#pragma once
/// \file
/// Pixel connectivity shared by outlines and seed fills.

namespace shadelab::core {

/// Which neighbours of a pixel are adjacent: the 4 sharing an edge, or those plus the 4 diagonal.
enum class Connectivity : int { k4 = 4, k8 = 8 };

/// The outline connectivity that a fill of `fill` connectivity cannot leak through: a closed
/// 4-connected curve separates the plane for 8-connected fills, an 8-connected (Bresenham) one
/// for 4-connected fills (digital topology's 4/8 pairing).
constexpr Connectivity sealing_outline(Connectivity fill) noexcept {
    return fill == Connectivity::k8 ? Connectivity::k4 : Connectivity::k8;
}

}  // namespace shadelab::core
