# Tests of core/common: the executor and its thread pool (with renders under load).
shadelab_test(NAME core_common_test LABEL unit THREADS SOURCES thread_pool_test.cpp check_test.cpp)
