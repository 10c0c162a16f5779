target_sources(shadelab_api PRIVATE render_request.cpp)
