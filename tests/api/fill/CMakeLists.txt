# Tests of api/fill: shadelab_test(NAME ... LABEL ... SOURCES ...)
shadelab_test(NAME api_fill_test LABEL unit SOURCES fill_request_test.cpp fill_steps_test.cpp)
target_compile_options(api_fill_test PRIVATE -ffp-contract=off)
