#pragma once
/// \file
/// The request limits of the v1 API ("Default limits"). The server fills them from flags and
/// environment variables; api checks untrusted sizes against them before anything is allocated.

#include <cstddef>
#include <cstdint>

namespace shadelab::api {

struct Limits {
    int max_dimension = 8192;                     ///< width and height 1..max_dimension
    std::int64_t max_pixels = 16'777'216;         ///< width * height
    std::int64_t max_vertices = 2'000'000;        ///< per request, after tessellation
    std::int64_t max_faces = 2'000'000;           ///< per request, after tessellation
    int max_random_problems = 100;                ///< `count` of random problem sets
};

}  // namespace shadelab::api
