# Google Benchmark target `bench` (release preset: SHADELAB_BUILD_BENCH=ON). One source a concept.
find_package(benchmark REQUIRED)
add_executable(bench
  render_bench.cpp
)
target_link_libraries(bench PRIVATE shadelab::api benchmark::benchmark shadelab_warnings)

# Optional reference renderer: Mesa's OSMesa (llvmpipe), when libosmesa6-dev is installed.
pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
if(OSMESA_FOUND)
  target_compile_definitions(bench PRIVATE SHADELAB_HAVE_OSMESA)
  target_link_libraries(bench PRIVATE PkgConfig::OSMESA)
endif()
