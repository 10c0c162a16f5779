target_sources(shadelab_api PRIVATE fill_request.cpp fill_steps.cpp)
