shadelab_test(NAME api_transform_test LABEL unit SOURCES
  transform_json_test.cpp
  transform_request_test.cpp
  problems_test.cpp
  check_credit_test.cpp
)
