# Tests of core/raster: shadelab_test(NAME ... LABEL ... SOURCES ...)
shadelab_test(NAME raster_test LABEL unit SOURCES
  parity_fill_test.cpp
  line_test.cpp
  outline_test.cpp
  seed_fill_test.cpp
  fill_scene_test.cpp
)
# The oracle evaluates the crossing formula as written, like the fill (no fused multiply-add).
target_compile_options(raster_test PRIVATE -ffp-contract=off)
