target_sources(shadelab_core PRIVATE
  camera.cpp
  clip.cpp
  face_seed_fill.cpp
  renderer.cpp
)
