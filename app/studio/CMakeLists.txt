# fivebar-studio: the Qt front end (a thin main over fivebar_ui).
set(CMAKE_AUTOMOC ON)
add_executable(fivebar-studio main.cpp)
target_link_libraries(fivebar-studio PRIVATE fivebar_ui fivebar_warnings)
