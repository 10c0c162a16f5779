# Google Benchmark workloads (`bench` target; the release preset builds it). Run with
#   build/release/bench/bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
# Each helper adds its workloads to the list below.
find_package(benchmark REQUIRED)

add_executable(bench
  compare_bench.cpp
  fill_bench.cpp
  png_bench.cpp
  render_bench.cpp
  transform_bench.cpp
)
# OpenImageIO: png_bench.cpp runs the PNG encoder shadelab used before (OIIO's writer) as a peer.
target_link_libraries(bench PRIVATE shadelab::api benchmark::benchmark benchmark::benchmark_main
                      OpenImageIO::OpenImageIO shadelab_warnings)
# The parity fill's crossings are evaluated as written on both sides of a comparison.
target_compile_options(bench PRIVATE -ffp-contract=off)

# OpenCV is optional: when its core and imgproc development files are present, the same
# workloads also run through cv::fillPoly / cv::floodFill in this binary, so ratios come from one
# run. Debian splits OpenCV's development files; libopencv-core-dev and libopencv-imgproc-dev
# ship headers and libraries but no CMake config (libopencv-dev has it), hence the fallback.
find_package(OpenCV QUIET COMPONENTS core imgproc)
if(OpenCV_FOUND)
  target_link_libraries(bench PRIVATE ${OpenCV_LIBS})
  target_include_directories(bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(bench PRIVATE SHADELAB_BENCH_OPENCV=1)
else()
  find_path(SHADELAB_OPENCV_INCLUDE opencv2/imgproc.hpp PATH_SUFFIXES opencv4)
  find_library(SHADELAB_OPENCV_CORE opencv_core)
  find_library(SHADELAB_OPENCV_IMGPROC opencv_imgproc)
  if(SHADELAB_OPENCV_INCLUDE AND SHADELAB_OPENCV_CORE AND SHADELAB_OPENCV_IMGPROC)
    target_include_directories(bench SYSTEM PRIVATE ${SHADELAB_OPENCV_INCLUDE})
    target_link_libraries(bench PRIVATE ${SHADELAB_OPENCV_IMGPROC} ${SHADELAB_OPENCV_CORE})
    target_compile_definitions(bench PRIVATE SHADELAB_BENCH_OPENCV=1)
    set(OpenCV_FOUND ON)
  endif()
endif()
if(OpenCV_FOUND)
  message(STATUS "bench: OpenCV comparisons enabled")
else()
  message(STATUS "bench: OpenCV not found, comparisons skipped")
endif()

# Mesa's OSMesa is optional: when libosmesa6-dev is present, render_bench.cpp also draws its mesh
# with llvmpipe (fixed-function GL_FLAT / GL_SMOOTH and a per-pixel GLSL shader) in this binary.
pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
if(OSMESA_FOUND)
  target_compile_definitions(bench PRIVATE SHADELAB_HAVE_OSMESA)
  target_link_libraries(bench PRIVATE PkgConfig::OSMESA)
  message(STATUS "bench: OSMesa (llvmpipe) comparisons enabled")
else()
  message(STATUS "bench: OSMesa not found, llvmpipe comparisons skipped")
endif()
