shadelab_test(NAME core_transform_test LABEL unit SOURCES
  transform_step_test.cpp
  exact_number_test.cpp
  expression_test.cpp
  solution_test.cpp
  check_test.cpp
)
# Each repeats transform_step_test.cpp's kDeg: outside the sanitizer trees' unity batches.
set_source_files_properties(solution_test.cpp check_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
