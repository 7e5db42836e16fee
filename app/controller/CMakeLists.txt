# fivebar-controller: the real-time controller process serving the link of core/link over TCP.
find_package(Threads REQUIRED)
add_executable(fivebar-controller
  main.cpp envelope.cpp control_loop.cpp server.cpp upload_worker.cpp)
target_link_libraries(fivebar-controller PRIVATE fivebar_core CLI11::CLI11 Threads::Threads
  fivebar_warnings)
target_compile_definitions(fivebar-controller PRIVATE FIVEBAR_VERSION="${PROJECT_VERSION}")
