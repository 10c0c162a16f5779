# Sources of core/raster: target_sources(shadelab_core PRIVATE ...)
