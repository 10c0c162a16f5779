# Sources of core/render: target_sources(shadelab_core PRIVATE ...)
