shadelab_test(NAME api_transform_test LABEL unit SOURCES
  transform_json_test.cpp
  transform_request_test.cpp
  problems_test.cpp
  check_credit_test.cpp
)
# Its kLecture12 is a json, transform_request_test.cpp's the text: outside the unity batches.
set_source_files_properties(check_credit_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
