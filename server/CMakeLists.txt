# shadelab_server: HTTP (Boost.Beast), routing, limits, job queue, workers. The `shadelab`
# executable is the server (`shadelab serve`) and the offline CLI (`shadelab fill REQ.json`).
add_library(shadelab_server STATIC
  cli.cpp
)
add_library(shadelab::server ALIAS shadelab_server)
target_include_directories(shadelab_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadelab_server
  PUBLIC shadelab::api Boost::headers CLI11::CLI11 Threads::Threads
  PRIVATE shadelab_warnings)
target_compile_definitions(shadelab_server PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW
  BOOST_ASIO_NO_DEPRECATED)

add_executable(shadelab main.cpp)
target_link_libraries(shadelab PRIVATE shadelab::server shadelab_warnings)
