# fivebar-bench: Google Benchmark, built by default, not run by the tests.
file(GLOB _bench_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(fivebar-bench ${_bench_src})
target_link_libraries(fivebar-bench PRIVATE fivebar_core benchmark::benchmark fivebar_warnings)
if(NOT FIVEBAR_CORE_ONLY AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ui/CMakeLists.txt)
  add_subdirectory(ui)
endif()
