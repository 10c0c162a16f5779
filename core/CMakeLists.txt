# shadelab_core: the renderer, fills and transforms. std + GLM only: linking anything else here
# is a review error, and the include check in tests/CMakeLists.txt fails the build if it happens.
add_library(shadelab_core STATIC
  common/thread_pool.cpp
  image/image.cpp
)
add_library(shadelab::core ALIAS shadelab_core)
target_include_directories(shadelab_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadelab_core PUBLIC glm::glm Threads::Threads PRIVATE shadelab_warnings)
# Crossing x must come out the same on every edge that shares endpoints: no fused multiply-add.
target_compile_options(shadelab_core PRIVATE -ffp-contract=off)
target_compile_definitions(shadelab_core PUBLIC GLM_FORCE_CXX17 GLM_ENABLE_EXPERIMENTAL)

# One folder a concept; each adds its sources with target_sources(shadelab_core PRIVATE ...).
add_subdirectory(raster)      # parity and seed fills (fill issue)
add_subdirectory(geometry)    # meshes, primitives, OBJ (renderer issue)
add_subdirectory(shading)     # the illumination model (renderer issue)
add_subdirectory(render)      # camera, meshes, illumination, flat/Gouraud/Phong (renderer issue)
add_subdirectory(transform)   # rotation matrices, exact forms, checking (transform issue)
add_subdirectory(compare)     # image comparison metrics (grading issue)
shadelab_sanitizer_unity(shadelab_core)   # cmake/sanitize.cmake (render_avx2.cpp stays out)
