# examples/grade.py: its client and report wording against a stub service (unit), and the whole
# sample assignment graded through the real `shadelab serve` (server).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME grade.client COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_client_test.py)
set_tests_properties(grade.client PROPERTIES LABELS unit TIMEOUT 120)

add_test(NAME grade.sample_against_server
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_server_test.py
          --shadelab $<TARGET_FILE:shadelab> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(grade.sample_against_server PROPERTIES LABELS server TIMEOUT 600)
