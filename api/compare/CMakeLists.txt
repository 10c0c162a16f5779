target_sources(shadelab_api PRIVATE compare_mistakes.cpp compare_request.cpp)
