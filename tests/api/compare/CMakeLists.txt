# Tests of api/compare: shadelab_test(NAME ... LABEL ... SOURCES ...)
# OIIO only to write an RGBA candidate (alpha must be ignored).
shadelab_test(NAME api_compare_test LABEL unit SOURCES compare_request_test.cpp
  LIBS OpenImageIO::OpenImageIO)
