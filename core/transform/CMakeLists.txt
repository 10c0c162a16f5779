target_sources(shadelab_core PRIVATE
  transform_step.cpp
  exact_number.cpp
  exact_matrix.cpp
  expression.cpp
  solution.cpp
  check.cpp
)
