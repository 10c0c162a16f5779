# The loopback fleet: redis-server, nginx and three `shadelab serve` replicas on ephemeral ports
# (scripts/install-deps.sh installs both servers). About a minute on 2 cores.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(REDIS_SERVER redis-server PATHS /usr/bin /usr/sbin REQUIRED)
find_program(NGINX nginx PATHS /usr/sbin /usr/bin REQUIRED)
get_filename_component(NGINX_DIR ${NGINX} DIRECTORY)
get_filename_component(REDIS_DIR ${REDIS_SERVER} DIRECTORY)

add_test(NAME fleet.redis_nginx_three_replicas
  COMMAND ${CMAKE_COMMAND} -E env "PATH=${NGINX_DIR}:${REDIS_DIR}:$ENV{PATH}"
          ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fleet_test.py
          --shadelab $<TARGET_FILE:shadelab>)
set_tests_properties(fleet.redis_nginx_three_replicas PROPERTIES LABELS server TIMEOUT 300
  RUN_SERIAL TRUE)

# A replica takes a job from the stream only when its estimated memory fits the replica's
# budget (budget_test.py: redis-server and two replicas; about 10 s).
add_test(NAME fleet.consumer_memory_budget
  COMMAND ${CMAKE_COMMAND} -E env "PATH=${REDIS_DIR}:$ENV{PATH}"
          ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/budget_test.py
          --shadelab $<TARGET_FILE:shadelab>)
set_tests_properties(fleet.consumer_memory_budget PROPERTIES LABELS server TIMEOUT 180
  RUN_SERIAL TRUE)

# How the fleet tests start redis-server and nginx when the port they are given is taken
# (ports_test.py: real servers, first ports held by the test; and the fleet test's retry of a
# 503 from a replica it cut from Redis; under a second).
add_test(NAME fleet.ports_taken_by_another_process
  COMMAND ${CMAKE_COMMAND} -E env "PATH=${NGINX_DIR}:${REDIS_DIR}:$ENV{PATH}"
          ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/ports_test.py)
set_tests_properties(fleet.ports_taken_by_another_process PROPERTIES LABELS server TIMEOUT 60)
