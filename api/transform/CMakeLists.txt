target_sources(shadelab_api PRIVATE transform_request.cpp problems.cpp)
