shadelab_test(NAME core_transform_test LABEL unit SOURCES
  transform_step_test.cpp
)
