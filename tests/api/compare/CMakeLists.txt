# Tests of api/compare: shadelab_test(NAME ... LABEL ... SOURCES ...)
