# Tests of core/compare: shadelab_test(NAME ... LABEL ... SOURCES ...)
# OIIO is linked only to check the metrics against ImageBufAlgo::compare (core itself never uses it).
shadelab_test(NAME core_compare_test LABEL unit SOURCES image_compare_test.cpp
  LIBS OpenImageIO::OpenImageIO)
