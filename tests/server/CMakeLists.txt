# Tests of server: in-process servers on ephemeral loopback ports, a real HTTP client, and the
# binary as a child process for signals.
add_library(shadelab_server_test_support STATIC test_client.cpp)
target_link_libraries(shadelab_server_test_support PUBLIC shadelab::server PRIVATE shadelab_warnings)

shadelab_test(NAME server_test LABEL server SOURCES
  http_text_test.cpp
  server_test.cpp
  jobs_test.cpp
  openapi_test.cpp
  hostile_test.cpp
  integration_test.cpp
  openapi_fields_test.cpp
  LIBS shadelab_server_test_support OpenImageIO::OpenImageIO)

# The playground's routes (the embedded page, the GET image URLs): a binary of its own, so a
# change to the page or the URL scheme rebuilds one test file.
shadelab_test(NAME playground_test LABEL server SOURCES playground_test.cpp
  LIBS shadelab_server_test_support ZLIB::ZLIB)

shadelab_test(NAME server_process_test LABEL server SOURCES process_test.cpp
  LIBS shadelab_server_test_support)
target_compile_definitions(server_process_test PRIVATE SHADELAB_EXE="$<TARGET_FILE:shadelab>")
add_dependencies(server_process_test shadelab)
