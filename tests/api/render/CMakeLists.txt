# Tests of api/render: shadelab_test(NAME ... LABEL ... SOURCES ...)
shadelab_test(NAME render_api_test LABEL unit SOURCES
  render_request_test.cpp
)
