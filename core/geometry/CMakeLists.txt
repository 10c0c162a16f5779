target_sources(shadelab_core PRIVATE
  mesh.cpp
  primitives.cpp
  obj.cpp
)
