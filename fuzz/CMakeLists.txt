# libFuzzer targets (SHADELAB_BUILD_FUZZ=ON, clang only; the asan-ubsan preset turns it on).
# fuzz/run.sh builds request_fuzz in that tree and runs it for a bounded time: the tree's tests
# link the same instrumented core and api objects (the coverage hooks are the sanitizer runtime's
# no-ops there).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHADELAB_BUILD_FUZZ needs clang (libFuzzer): use fuzz/run.sh")
endif()

# Coverage feedback from the code under test, not only from the target.
foreach(lib shadelab_core shadelab_api)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

add_executable(request_fuzz request_fuzz.cpp)
target_link_libraries(request_fuzz PRIVATE shadelab::api shadelab_warnings)
target_compile_options(request_fuzz PRIVATE -fsanitize=fuzzer)
target_link_options(request_fuzz PRIVATE -fsanitize=fuzzer)
