# Google Benchmark target `bench` (SHADELAB_BUILD_BENCH=ON, the `release` preset).
find_package(benchmark REQUIRED)
add_executable(bench
  transform_bench.cpp
)
target_link_libraries(bench PRIVATE shadelab::api benchmark::benchmark_main shadelab_warnings)
