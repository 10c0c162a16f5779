# Tests of core/render (and core/geometry, core/shading, which the renderer owns)
shadelab_test(NAME render_core_test LABEL unit SOURCES
  primitives_test.cpp
  illumination_test.cpp
  clip_test.cpp
  renderer_test.cpp
)
# The one-, two- and four-lane loops against each other and the lecture's model, in one process.
shadelab_test(NAME render_simd_test LABEL unit SOURCES simd_paths_test.cpp)
