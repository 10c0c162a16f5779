# Google Benchmark target `bench` (release preset: SHADELAB_BUILD_BENCH=ON). One source a concept.
find_package(benchmark REQUIRED)
add_executable(bench
  render_bench.cpp
)
target_link_libraries(bench PRIVATE shadelab::api benchmark::benchmark shadelab_warnings)
