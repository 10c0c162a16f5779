# Tests of core/raster: shadelab_test(NAME ... LABEL ... SOURCES ...)
