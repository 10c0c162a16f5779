#pragma once
/// \file
/// The choice of loops of an operation with several widths of the same loops (core/shading/
/// lanes.h): made once per operation from configuration (the server's `--simd`), never read from
/// the environment inside core.

namespace shadelab::core {

/// Which pixel and vertex loops an operation runs. Every choice gives the same bytes (the tests hold
/// them to it); they differ in speed only. kScalar is the reference: one pixel at a time, the
/// loops a reader can follow against the lecture.
enum class Simd {
    kAuto,    ///< the widest this CPU runs: kAvx2 where available, else kSse2
    kAvx2,    ///< four lanes (x86-64 CPUs with AVX2; elsewhere kSse2 runs)
    kSse2,    ///< two lanes (the x86-64 baseline; GCC vectors on other CPUs)
    kScalar,  ///< one lane
};

}  // namespace shadelab::core
