shadelab_test(NAME core_transform_test LABEL unit SOURCES
  transform_step_test.cpp
  exact_number_test.cpp
  expression_test.cpp
  solution_test.cpp
  check_test.cpp
)
