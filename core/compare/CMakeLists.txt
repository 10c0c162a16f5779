# Sources of core/compare: target_sources(shadelab_core PRIVATE ...)
target_sources(shadelab_core PRIVATE image_compare.cpp)
