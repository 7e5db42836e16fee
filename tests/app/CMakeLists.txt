# Tests that run the built programs as a user would: test_app drives the `fivebar` command line
# tool through the shell (popen) and checks exit codes, messages and the files it writes.
file(GLOB _app_test_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# controller_test.cpp is test_controller (below).
list(FILTER _app_test_src EXCLUDE REGEX "controller_test\\.cpp$")
if(TARGET fivebar AND _app_test_src)
  add_executable(test_app ${_app_test_src})
  target_link_libraries(test_app PRIVATE fivebar_core GTest::gtest GTest::gtest_main fivebar_warnings)
  target_compile_definitions(test_app PRIVATE
    FIVEBAR_CLI="$<TARGET_FILE:fivebar>"
    FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIVEBAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # The tests run the executable: build it first.
  add_dependencies(test_app fivebar)
  gtest_discover_tests(test_app DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "app")
endif()

# test_controller starts fivebar-controller (fork/exec, --port 0) and talks to it over
# 127.0.0.1 with the blocking client of link_client.hpp.
if(TARGET fivebar-controller AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/controller_test.cpp)
  add_executable(test_controller ${CMAKE_CURRENT_SOURCE_DIR}/controller_test.cpp)
  target_link_libraries(test_controller PRIVATE fivebar_core GTest::gtest GTest::gtest_main
    fivebar_warnings)
  target_compile_definitions(test_controller PRIVATE
    FIVEBAR_CONTROLLER="$<TARGET_FILE:fivebar-controller>"
    FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIVEBAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(test_controller fivebar-controller)
  gtest_discover_tests(test_controller DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "app")
endif()
