# Tests of core/render (and core/geometry, core/shading, which the renderer owns)
shadelab_test(NAME render_core_test LABEL unit SOURCES
  primitives_test.cpp
  illumination_test.cpp
  clip_test.cpp
  renderer_test.cpp
)
