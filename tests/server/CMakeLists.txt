# Tests of server: shadelab_test(NAME ... LABEL ... SOURCES ...)
