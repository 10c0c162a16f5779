# Tests of core/compare: shadelab_test(NAME ... LABEL ... SOURCES ...)
