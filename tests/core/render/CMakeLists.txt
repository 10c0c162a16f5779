# Tests of core/render
shadelab_test(NAME render_core_test LABEL unit SOURCES
  clip_test.cpp
  renderer_test.cpp
)
# The one-, two- and four-lane loops against each other and the lecture's model, in one process.
shadelab_test(NAME render_simd_test LABEL unit SOURCES simd_paths_test.cpp)
