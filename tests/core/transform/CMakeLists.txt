# Tests of core/transform: shadelab_test(NAME ... LABEL ... SOURCES ...)
