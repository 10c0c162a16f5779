# Tests of core/render: shadelab_test(NAME ... LABEL ... SOURCES ...)
