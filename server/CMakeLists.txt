# shadelab_server: HTTP (Boost.Beast), routing, limits, job queue, workers. The `shadelab`
# executable is the server (`shadelab serve`) and the offline CLI (`shadelab fill REQ.json`).

# The OpenAPI document is compiled in (GET /openapi.json serves these exact bytes).
set(OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp)
add_custom_command(
  OUTPUT ${OPENAPI_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/openapi.json -DOUTPUT=${OPENAPI_CPP}
          -DHEADER=server/openapi_document.h -DFUNCTION=openapi_document
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Embedding server/openapi.json")
# The page and KaTeX, compiled in (GET /, GET /static/{path}).
include(static_assets.cmake)

add_library(shadelab_server STATIC
  access_log.cpp
  admission.cpp
  app_state.cpp
  cached_run.cpp
  cli.cpp
  config.cpp
  events.cpp
  execution.cpp
  http_session.cpp
  job_backend.cpp
  job_store.cpp
  listener.cpp
  metrics.cpp
  redis_client.cpp
  redis_job_backend.cpp
  responses.cpp
  result_cache.cpp
  exchange.cpp
  gauges.cpp
  http_text.cpp
  job_routes.cpp
  playground_routes.cpp
  route_table.cpp
  router.cpp
  service_routes.cpp
  work_routes.cpp
  server.cpp
  session_timer.cpp
  static_files.cpp
  thread_roles.cpp
  work_queue.cpp
  ${OPENAPI_CPP}
  ${SHADELAB_STATIC_SOURCES}
)
add_library(shadelab::server ALIAS shadelab_server)
target_include_directories(shadelab_server PUBLIC ${PROJECT_SOURCE_DIR})
# Redis: Debian's hiredis (libhiredis-dev), through its pkg-config file.
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
target_link_libraries(shadelab_server
  PUBLIC shadelab::api Boost::headers CLI11::CLI11 Threads::Threads
  PRIVATE PkgConfig::HIREDIS shadelab_warnings)
target_compile_definitions(shadelab_server PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW
  BOOST_ASIO_NO_DEPRECATED)
# redis_job_backend.cpp repeats job_store.cpp's kJobOverhead and result_cache.cpp's now_ms().
set_source_files_properties(${OPENAPI_CPP} ${SHADELAB_STATIC_SOURCES} redis_job_backend.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
shadelab_sanitizer_unity(shadelab_server)   # cmake/sanitize.cmake

add_executable(shadelab main.cpp)
target_link_libraries(shadelab PRIVATE shadelab::server shadelab_warnings)

# The bare Beast "hello" server: the ceiling the load benchmark compares /healthz with.
add_executable(beast_hello ${PROJECT_SOURCE_DIR}/bench/load/beast_hello.cpp)
target_link_libraries(beast_hello PRIVATE Boost::headers Threads::Threads shadelab_warnings)
target_compile_definitions(beast_hello PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
