# Tests of core/shading (the lecture's illumination model).
shadelab_test(NAME shading_test LABEL unit SOURCES illumination_test.cpp)
