target_sources(shadelab_core PRIVATE
  transform_step.cpp
)
