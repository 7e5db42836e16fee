# fivebar-bench: Google Benchmark, built by default, not run by the tests.
file(GLOB _bench_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER _bench_src EXCLUDE REGEX "/bench_mujoco\\.cpp$")
# MujocoStep/fivebar (bench_mujoco.cpp) is built when MuJoCo is found (Debian: libmujoco-dev).
# Debian 12's mujocoConfig.cmake names a non-existent include directory (/usr/include/libqhull_r),
# which makes its imported target fail at generation, so the header and library are looked up
# directly.
find_path(FIVEBAR_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(FIVEBAR_MUJOCO_LIBRARY NAMES mujoco)
if(FIVEBAR_MUJOCO_INCLUDE_DIR AND FIVEBAR_MUJOCO_LIBRARY)
  message(STATUS "fivebar-bench: MuJoCo found (${FIVEBAR_MUJOCO_LIBRARY}): MujocoStep/fivebar is built")
  list(APPEND _bench_src ${CMAKE_CURRENT_SOURCE_DIR}/bench_mujoco.cpp)
else()
  message(STATUS "fivebar-bench: MuJoCo not found: MujocoStep/fivebar is not built")
endif()
add_executable(fivebar-bench ${_bench_src})
target_link_libraries(fivebar-bench PRIVATE fivebar_core benchmark::benchmark fivebar_warnings)
if(FIVEBAR_MUJOCO_INCLUDE_DIR AND FIVEBAR_MUJOCO_LIBRARY)
  target_include_directories(fivebar-bench SYSTEM PRIVATE ${FIVEBAR_MUJOCO_INCLUDE_DIR})
  target_link_libraries(fivebar-bench PRIVATE ${FIVEBAR_MUJOCO_LIBRARY})
endif()
# fivebar-bench-jitter: the controller loop's period jitter while streaming telemetry.
if(TARGET fivebar-controller)
  add_executable(fivebar-bench-jitter ${CMAKE_CURRENT_SOURCE_DIR}/jitter/jitter.cpp)
  target_link_libraries(fivebar-bench-jitter PRIVATE fivebar_core fivebar_warnings)
  target_include_directories(fivebar-bench-jitter PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(fivebar-bench-jitter PRIVATE FIVEBAR_CONTROLLER="$<TARGET_FILE:fivebar-controller>")
  add_dependencies(fivebar-bench-jitter fivebar-controller)
endif()
if(NOT FIVEBAR_CORE_ONLY AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ui/CMakeLists.txt)
  add_subdirectory(ui)
endif()
# fivebar-bench-bounded: peak memory of a one-hour run and time per segment of long scenarios,
# on `fivebar run` child processes (issue #13).
if(TARGET fivebar)
  add_executable(fivebar-bench-bounded ${CMAKE_CURRENT_SOURCE_DIR}/bounded/bench_bounded.cpp)
  target_link_libraries(fivebar-bench-bounded PRIVATE fivebar_warnings)
  target_include_directories(fivebar-bench-bounded PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(fivebar-bench-bounded PRIVATE FIVEBAR_CLI="$<TARGET_FILE:fivebar>")
  add_dependencies(fivebar-bench-bounded fivebar)
endif()
