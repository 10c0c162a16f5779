# Sources of core/raster: target_sources(shadelab_core PRIVATE ...)
target_sources(shadelab_core PRIVATE
  parity_fill.cpp
  line.cpp
  outline.cpp
  region_mask.cpp
  seed_fill.cpp
  fill_scene.cpp
)
