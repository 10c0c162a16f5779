target_sources(shadelab_api PRIVATE
  transform_json.cpp
  problem_json.cpp
  transform_request.cpp
  check_text.cpp
  problems.cpp
)
