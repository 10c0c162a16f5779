# Tests of api/fill: shadelab_test(NAME ... LABEL ... SOURCES ...)
