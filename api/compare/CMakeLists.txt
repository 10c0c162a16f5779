target_sources(shadelab_api PRIVATE compare_request.cpp)
