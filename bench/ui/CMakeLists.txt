# fivebar-bench-ui: the studio's responsiveness (Google Benchmark, offscreen Qt).
set(CMAKE_AUTOMOC ON)
add_executable(fivebar-bench-ui bench_ui.cpp)
target_link_libraries(fivebar-bench-ui PRIVATE fivebar_ui benchmark::benchmark fivebar_warnings)
