# libFuzzer targets (SHADELAB_BUILD_FUZZ=ON, clang only). fuzz/run.sh configures a clang build
# with AddressSanitizer and UBSan and runs the target for a bounded time.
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
