# Tests of core/geometry (primitives, meshes, OBJ).
shadelab_test(NAME geometry_test LABEL unit SOURCES primitives_test.cpp)
