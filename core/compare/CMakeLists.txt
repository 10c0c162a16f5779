# Sources of core/compare: target_sources(shadelab_core PRIVATE ...)
