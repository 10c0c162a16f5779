target_sources(shadelab_core PRIVATE
  illumination.cpp
)
