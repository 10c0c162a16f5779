# docker/ and deploy/kubernetes/ restate the service's limits and flags: held to the binary's own
# defaults (`shadelab serve --help`), and docker/nginx.conf checked by `nginx -t`. Under a second.
find_program(SHADELAB_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(NGINX nginx PATHS /usr/sbin /usr/bin REQUIRED)
get_filename_component(NGINX_DIR ${NGINX} DIRECTORY)
add_test(NAME deploy.files_agree_with_the_service
  COMMAND ${CMAKE_COMMAND} -E env "PATH=${NGINX_DIR}:$ENV{PATH}"
          ${SHADELAB_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/deploy_files_test.py
          --shadelab $<TARGET_FILE:shadelab> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.files_agree_with_the_service PROPERTIES LABELS server TIMEOUT 60)
