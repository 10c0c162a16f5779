# Sources of core/raster: target_sources(shadelab_core PRIVATE ...)
target_sources(shadelab_core PRIVATE
  parity_fill.cpp
)
