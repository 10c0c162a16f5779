# Sources of core/transform: target_sources(shadelab_core PRIVATE ...)
