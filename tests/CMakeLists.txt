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

foreach(area model control analysis sim io link)
  fivebar_area_test(${area} fivebar_core)
endforeach()
if(NOT FIVEBAR_CORE_ONLY)
  fivebar_area_test(ui fivebar_ui Qt6::Test)
endif()
# Tests that run the installed programs (CLI, controller) live in tests/app.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
# libFuzzer targets (clang, -DFIVEBAR_FUZZ=ON): scripts/fuzz builds and runs them.
if(FIVEBAR_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
