# Tests of server: in-process servers on ephemeral loopback ports, a real HTTP client, and the
# binary as a child process for signals.
add_library(shadelab_server_test_support STATIC test_client.cpp)
target_link_libraries(shadelab_server_test_support PUBLIC shadelab::server GTest::gtest PRIVATE shadelab_warnings)

shadelab_test(NAME server_test LABEL server THREADS SOURCES
  http_text_test.cpp
  session_timer_test.cpp
  http_rfc_test.cpp
  admission_test.cpp
  server_test.cpp
  jobs_test.cpp
  openapi_test.cpp
  hostile_test.cpp
  integration_test.cpp
  openapi_fields_test.cpp
  thread_roles_test.cpp
  LIBS shadelab_server_test_support OpenImageIO::OpenImageIO)

# The result cache, the Redis client's state events and the job routes without Redis (a target
# of its own: it builds quickly).
shadelab_test(NAME server_cache_test LABEL server THREADS SOURCES cache_test.cpp
  redis_client_test.cpp LIBS shadelab_server_test_support)

# server/openapi.json against the running service, with an independent validator (Debian's
# python3-jsonschema, JSON Schema 2020-12): every example, every sample in openapi_samples/.
find_program(SHADELAB_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME openapi.validates_every_response
  COMMAND ${SHADELAB_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/openapi_validate.py
          --exe $<TARGET_FILE:shadelab> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(openapi.validates_every_response PROPERTIES LABELS server TIMEOUT 600)

# The playground's routes (the embedded page, the GET image URLs): a binary of its own, so a
# change to the page or the URL scheme rebuilds one test file.
shadelab_test(NAME playground_test LABEL server SOURCES playground_test.cpp
  LIBS shadelab_server_test_support ZLIB::ZLIB)

shadelab_test(NAME server_process_test LABEL server THREADS SOURCES process_test.cpp
  LIBS shadelab_server_test_support)
target_compile_definitions(server_process_test PRIVATE SHADELAB_EXE="$<TARGET_FILE:shadelab>")
add_dependencies(server_process_test shadelab)

