# One test executable per area, each a GoogleTest binary registered with CTest.
include(GoogleTest)

function(fivebar_area_test area)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT _src)
    return()
  endif()
  add_executable(test_${area} ${_src})
  target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main fivebar_warnings)
  target_compile_definitions(test_${area} PRIVATE
    FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIVEBAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${area}" ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endfunction()

# A test binary that also runs the command line tool: fivebar_cli_test(NAME LABEL SOURCES...),
# FIVEBAR_CLI naming the built fivebar.
function(fivebar_cli_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fivebar_core GTest::gtest GTest::gtest_main
    fivebar_warnings)
  target_compile_definitions(${name} PRIVATE
    FIVEBAR_CLI="$<TARGET_FILE:fivebar>"
    FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIVEBAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(${name} fivebar)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${label}")
endfunction()

foreach(area model params control analysis sim io link)
  fivebar_area_test(${area} fivebar_core)
endforeach()
if(NOT FIVEBAR_CORE_ONLY)
  fivebar_area_test(ui fivebar_ui Qt6::Test)
  # The screenshot test runs the built studio as a user would (--screenshot --size).
  if(TARGET test_ui AND TARGET fivebar-studio)
    target_compile_definitions(test_ui PRIVATE FIVEBAR_STUDIO="$<TARGET_FILE:fivebar-studio>")
    add_dependencies(test_ui fivebar-studio)
  endif()
endif()
# The studio's link panel against real fivebar-controller processes (QProcess, loopback).
if(NOT FIVEBAR_CORE_ONLY AND TARGET fivebar-controller AND TARGET fivebar-studio AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/studio_link)
  file(GLOB _studio_link_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/studio_link/*.cpp)
  add_executable(test_studio_link ${_studio_link_src} ${CMAKE_CURRENT_SOURCE_DIR}/ui/qt_environment.cpp)
  target_link_libraries(test_studio_link PRIVATE fivebar_ui Qt6::Test GTest::gtest GTest::gtest_main fivebar_warnings)
  target_compile_definitions(test_studio_link PRIVATE
    FIVEBAR_CONTROLLER="$<TARGET_FILE:fivebar-controller>"
    FIVEBAR_STUDIO="$<TARGET_FILE:fivebar-studio>"
    FIVEBAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FIVEBAR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(test_studio_link fivebar-controller fivebar-studio)
  gtest_discover_tests(test_studio_link DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "ui" ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()
# The tuner of issue #18 (core/tune/optimizer.hpp and `fivebar tune`): a binary of its own,
# label tune.
if(TARGET fivebar AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tune/optimizer_test.cpp)
  fivebar_cli_test(test_tune_optimizer tune ${CMAKE_CURRENT_SOURCE_DIR}/tune/optimizer_test.cpp)
endif()
# Tests that run the installed programs (CLI, controller) live in tests/app.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
# The robustness suite against bad input (tests/robustness, label robustness).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/robustness/CMakeLists.txt)
  add_subdirectory(robustness)
endif()
# libFuzzer targets (clang, -DFIVEBAR_FUZZ=ON): scripts/fuzz builds and runs them.
if(FIVEBAR_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
# The core's layering: an include that runs upward does not resolve (tests/layers).
add_test(NAME CoreLayering
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.sh ${CMAKE_CXX_COMPILER}
    ${PROJECT_BINARY_DIR}/core/layers ${PROJECT_SOURCE_DIR}
    "-I$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,;-I>"
    "-I$<JOIN:$<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>,;-I>"
    "-I$<JOIN:${BULLET_INCLUDE_DIRS},;-I>"
  COMMAND_EXPAND_LISTS)
set_tests_properties(CoreLayering PROPERTIES LABELS "layers")
# The code follows .clang-format (tests/format; scripts/format rewrites it).
add_test(NAME Formatting COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(Formatting PROPERTIES LABELS "format")
# `cmake --install` into a temporary prefix, the installed programs started away from the trees
# (tests/install, cmake/Install.cmake). It builds nothing: the build must be complete.
if(TARGET fivebar-studio)
  set(_has_studio ON)
else()
  set(_has_studio OFF)
endif()
if(FIVEBAR_INSTALL_DATA)
  add_test(NAME Install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${_has_studio} ${FIVEBAR_APP_ID})
  set_tests_properties(Install PROPERTIES LABELS "install" TIMEOUT 120)
endif()
# The sweeps of issue #18 (core/tune/sweep.hpp and `fivebar sweep`): test_tune_sweep, from
# tests/tune/sweep*.cpp (the tuner's tests in tests/tune are a binary of their own).
file(GLOB _tune_sweep_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tune/sweep*.cpp)
if(_tune_sweep_src AND TARGET fivebar)
  fivebar_cli_test(test_tune_sweep tune ${_tune_sweep_src})
endif()
# The lessons of issue #16 (core/lesson and `fivebar lesson`): test_lesson, label lesson; and
# `fivebar lesson check ID` for every built-in lesson, so that no lesson's story can drift from
# the engine unnoticed (LessonCheck.<id>).
if(TARGET fivebar AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lesson/lesson_test.cpp)
  file(GLOB _lesson_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lesson/*.cpp)
  fivebar_cli_test(test_lesson lesson ${_lesson_src})
  file(GLOB _lesson_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/resources/lessons/*.json)
  foreach(_lesson ${_lesson_files})
    get_filename_component(_lesson_id ${_lesson} NAME_WE)
    add_test(NAME LessonCheck.${_lesson_id} COMMAND fivebar lesson check ${_lesson_id})
    set_tests_properties(LessonCheck.${_lesson_id} PROPERTIES LABELS "lesson" TIMEOUT 120)
  endforeach()
endif()
