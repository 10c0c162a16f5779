#pragma once
/// \file
/// Debug-only checks for programmer errors (pbrt's DCHECK). Degenerate *input* is never checked
/// with these: core handles it by the rules of each algorithm (an empty polygon fills nothing).

#include <cstdio>
#include <cstdlib>

#ifndef NDEBUG
#define SHADELAB_DCHECK(cond)                                                          \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            std::fprintf(stderr, "%s:%d: DCHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            std::abort();                                                              \
        }                                                                              \
    } while (false)
#else
#define SHADELAB_DCHECK(cond) \
    do {                      \
    } while (false && (cond))
#endif
