# The robustness suite (issue #13): one test per class of bad input a hostile user found
# (crash, hang, memory, exit code/message, silent acceptance, data loss, studio files), each
# with generated inputs and bounded in time and memory. The tests run the built programs
# through robustness_support.hpp (a child process with a timeout, a memory limit and its peak
# RSS) and, where a class lives below the programs, call the core directly.
file(GLOB _robustness_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(TARGET fivebar AND _robustness_src)
  add_executable(test_robustness ${_robustness_src})
  target_link_libraries(test_robustness PRIVATE fivebar_core GTest::gtest GTest::gtest_main
    fivebar_warnings)
  set(_robustness_defs
    FIVEBAR_CLI="$<TARGET_FILE:fivebar>"
    FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIVEBAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(test_robustness fivebar)
  if(TARGET fivebar-controller)
    list(APPEND _robustness_defs FIVEBAR_CONTROLLER="$<TARGET_FILE:fivebar-controller>")
    add_dependencies(test_robustness fivebar-controller)
  endif()
  if(TARGET fivebar-studio)
    list(APPEND _robustness_defs FIVEBAR_STUDIO="$<TARGET_FILE:fivebar-studio>")
    add_dependencies(test_robustness fivebar-studio)
  endif()
  target_compile_definitions(test_robustness PRIVATE ${_robustness_defs})
  gtest_discover_tests(test_robustness DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "robustness" TIMEOUT 120 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()
