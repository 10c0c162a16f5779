# shadelab_api: JSON and PNG to and from core types, validation. core + nlohmann + OIIO, and
# libdeflate for PNG encoding.
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
add_library(shadelab_api STATIC
  problem.cpp
  json_parse.cpp
  json_reader.cpp
  png_codec.cpp
  png_run_deflate.cpp
  operation.cpp
  json_writer.cpp
  image_envelope.cpp
  scene_url.cpp
)
add_library(shadelab::api ALIAS shadelab_api)
target_include_directories(shadelab_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadelab_api
  PUBLIC shadelab::core nlohmann_json::nlohmann_json
  PRIVATE OpenImageIO::OpenImageIO PkgConfig::LIBDEFLATE ZLIB::ZLIB shadelab_warnings)
target_compile_definitions(shadelab_api PRIVATE SHADELAB_VERSION="${SHADELAB_RENDERER_VERSION}")

add_subdirectory(fill)        # POST /v1/fill
add_subdirectory(render)      # POST /v1/render
add_subdirectory(transform)   # POST /v1/transform, /v1/check, problem sets
add_subdirectory(compare)     # POST /v1/compare
# transform_json.cpp repeats render_request.cpp's kRadPerDeg, check_text.cpp problem_json.cpp's
# vec_text: both compile on their own.
set_source_files_properties(transform/transform_json.cpp transform/check_text.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
shadelab_sanitizer_unity(shadelab_api)   # cmake/sanitize.cmake
