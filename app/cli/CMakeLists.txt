file(GLOB _cli_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(fivebar ${_cli_src})
target_link_libraries(fivebar PRIVATE fivebar_core CLI11::CLI11 fivebar_warnings)
target_compile_definitions(fivebar PRIVATE FIVEBAR_VERSION="${PROJECT_VERSION}")
