# Tests that run the built programs as a user would: test_app drives the `fivebar` command line
# tool through the shell (popen) and checks exit codes, messages and the files it writes.
file(GLOB _app_test_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# controller_test.cpp, controller_envelope_test.cpp and controller_attack_test.cpp are test
# executables of their own (below).
list(FILTER _app_test_src EXCLUDE REGEX "controller(_[a-z]+)?_test\\.cpp$")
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

# Tests that start fivebar-controller processes (fork/exec, --port 0) and talk to them over
# 127.0.0.1 with the blocking client of link_client.hpp:
#  - test_controller: upload and read-back, telemetry, watchdog, malformed input, secret;
#  - test_controller_attack: the attacks of issue #14 (each leaves the controller alive and
#    serving), also labelled robustness.
function(fivebar_controller_test name source labels)
  if(NOT TARGET fivebar-controller OR NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${source})
    return()
  endif()
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${source})
  target_link_libraries(${name} PRIVATE fivebar_core GTest::gtest GTest::gtest_main
    fivebar_warnings)
  target_compile_definitions(${name} PRIVATE
    FIVEBAR_CONTROLLER="$<TARGET_FILE:fivebar-controller>"
    FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIVEBAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(${name} fivebar-controller)
  # gtest_discover_tests (CMake 3.25) splits every property value at ";", so a list of labels
  # would make "robustness" a property name: the labels are set by a script that ctest includes
  # after the discovered tests.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_LIST ${name}_TESTS)
  set(label_script ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${label_script}
    "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${labels}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_script})
endfunction()
fivebar_controller_test(test_controller controller_test.cpp "app")
fivebar_controller_test(test_controller_attack controller_attack_test.cpp "app;robustness")

# test_controller_envelope: the envelope's pure functions (app/controller/envelope.cpp, compiled
# in), no process.
if(TARGET fivebar-controller AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/controller_envelope_test.cpp)
  add_executable(test_controller_envelope ${CMAKE_CURRENT_SOURCE_DIR}/controller_envelope_test.cpp
    ${PROJECT_SOURCE_DIR}/app/controller/envelope.cpp)
  target_link_libraries(test_controller_envelope PRIVATE fivebar_core GTest::gtest
    GTest::gtest_main fivebar_warnings)
  gtest_discover_tests(test_controller_envelope DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "app")
endif()
