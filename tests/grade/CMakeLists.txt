# The grading client (examples/grade.py, examples/grading/, the Gradescope and PrairieLearn
# bundles): its validator, client and formats against a stub service (unit), a class made by the
# test graded through the real `shadelab serve` in both languages (server), and the platform
# bundles run in their documented layouts against the real service (server).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME grade.client COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_client_test.py)
set_tests_properties(grade.client PROPERTIES LABELS unit TIMEOUT 300)

add_test(NAME grade.class_against_server
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_server_test.py
          --shadelab $<TARGET_FILE:shadelab> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(grade.class_against_server PROPERTIES LABELS server TIMEOUT 600)

add_test(NAME grade.bundles_against_server
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bundles_server_test.py
          --shadelab $<TARGET_FILE:shadelab> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(grade.bundles_against_server PROPERTIES LABELS server TIMEOUT 600)

add_test(NAME grade.compare_mistakes_against_server
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/compare_mistakes_server_test.py
          --shadelab $<TARGET_FILE:shadelab> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(grade.compare_mistakes_against_server PROPERTIES LABELS server TIMEOUT 300)
