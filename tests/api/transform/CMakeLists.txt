# Tests of api/transform: shadelab_test(NAME ... LABEL ... SOURCES ...)
