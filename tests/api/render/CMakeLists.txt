# Tests of api/render: shadelab_test(NAME ... LABEL ... SOURCES ...)
