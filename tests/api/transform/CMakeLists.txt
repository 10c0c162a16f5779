shadelab_test(NAME api_transform_test LABEL unit SOURCES
  transform_json_test.cpp
)
