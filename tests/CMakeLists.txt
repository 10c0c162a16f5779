find_package(GTest REQUIRED)
find_package(PNG REQUIRED)   # libpng: an independent reader of the PNG encoder's output
include(GoogleTest)

# Sanitizer trees (presets asan-ubsan and tsan) set SHADELAB_SANITIZE_LABEL: the tests such a run
# covers are labelled with it instead (one label: gtest_discover_tests splits a list of labels
# into separate properties), and the target `sanitize_tests` builds exactly their executables
# (scripts/test.sh builds it, then `ctest --preset asan-ubsan` / `--preset tsan`). ASan+UBSan
# covers every unit and server test; TSan the tests marked THREADS (the server, its queue, job
# store and sessions, the thread pool).
set(SHADELAB_SANITIZE_LABEL "" CACHE STRING "Label of the tests a sanitizer tree runs (asan-ubsan, tsan)")
add_custom_target(sanitize_tests)

# shadelab_test(NAME n LABEL unit|golden|server [THREADS] SOURCES ... [LIBS ...])
function(shadelab_test)
  cmake_parse_arguments(T "THREADS" "NAME;LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE shadelab::api ${T_LIBS} GTest::gtest_main GTest::gmock
                        shadelab_warnings)
  target_compile_definitions(${T_NAME} PRIVATE
    SHADELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SHADELAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(labels ${T_LABEL})
  if((SHADELAB_SANITIZE_LABEL STREQUAL "tsan" AND T_THREADS) OR
     (SHADELAB_SANITIZE_LABEL STREQUAL "asan-ubsan" AND T_LABEL MATCHES "^(unit|server)$"))
    set(labels ${SHADELAB_SANITIZE_LABEL})
    add_dependencies(sanitize_tests ${T_NAME})
  endif()
  gtest_discover_tests(${T_NAME} PROPERTIES LABELS ${labels} DISCOVERY_TIMEOUT 120)
  shadelab_sanitizer_unity(${T_NAME})   # unity batches in sanitizer trees (cmake/sanitize.cmake)
endfunction()

# The layering rule of STYLE.md: core is std + GLM only. Boost, nlohmann and OIIO headers all
# live in /usr/include, so target dependencies alone cannot catch a stray include: this can.
add_test(NAME layering.core_is_std_and_glm_only
  COMMAND sh -c "! grep -rnE '#include *[<\"](boost/|nlohmann/|OpenImageIO/|CLI/)' '${PROJECT_SOURCE_DIR}/core'")
set_tests_properties(layering.core_is_std_and_glm_only PROPERTIES LABELS unit)

shadelab_test(NAME foundation_test LABEL unit SOURCES
  core/image/image_test.cpp
  api/json_parse_test.cpp
  api/json_reader_test.cpp
  api/json_writer_test.cpp
  api/png_codec_test.cpp
  api/scene_url_test.cpp
  LIBS OpenImageIO::OpenImageIO PNG::PNG ZLIB::ZLIB)

add_subdirectory(core/raster)      # fill issue
add_subdirectory(core/geometry)
add_subdirectory(core/shading)
add_subdirectory(core/common)      # executor and thread pool
add_subdirectory(core/render)      # renderer issue
add_subdirectory(core/transform)   # transform issue
add_subdirectory(core/compare)     # grading issue
add_subdirectory(api/fill)
add_subdirectory(api/render)
add_subdirectory(api/transform)
add_subdirectory(api/compare)
add_subdirectory(server)           # HTTP service issue
add_subdirectory(grade)            # grading issue: examples/grade.py end to end
add_subdirectory(fleet)            # issue 14: Redis + nginx + three replicas on loopback
add_subdirectory(deploy)           # issue 14: docker/ and deploy/kubernetes/ against the service
add_subdirectory(golden)           # golden images of examples/fill and examples/render
add_subdirectory(web)              # playground issue: the page in Chromium (Playwright)
