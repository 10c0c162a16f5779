target_sources(shadelab_core PRIVATE
  camera.cpp
  clip.cpp
  face_seed_fill.cpp
  world.cpp
  vertex_stage.cpp
  face_stage.cpp
  binning.cpp
  rasterize.cpp
  span_shading.cpp
  renderer.cpp
)
# The four-lane loops: the files compiled for AVX2, chosen at run time per render.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(shadelab_core PRIVATE render_avx2.cpp geometry_avx2.cpp)
  # -mno-stv (GCC): its scalar-to-vector pass turns the triangle walk's integer min / max into
  # vector ones whose operands it spills as 4 bytes and reloads as 16, a store-to-load
  # forwarding stall on every triangle.
  set_source_files_properties(render_avx2.cpp geometry_avx2.cpp TARGET_DIRECTORY shadelab_core
                              PROPERTIES COMPILE_OPTIONS "-mavx2;$<$<CXX_COMPILER_ID:GNU>:-mno-stv>"
                                         SKIP_UNITY_BUILD_INCLUSION ON)
endif()
