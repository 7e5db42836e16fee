# Qt6 Widgets + QCustomPlot front end: a library used by the studio app and the UI tests.
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)
file(GLOB_RECURSE FIVEBAR_UI_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
if(FIVEBAR_UI_SOURCES)
  add_library(fivebar_ui STATIC ${FIVEBAR_UI_SOURCES} ${PROJECT_SOURCE_DIR}/resources/resources.qrc)
  target_include_directories(fivebar_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(fivebar_ui PUBLIC fivebar_core Qt6::Widgets Qt6::PrintSupport Qt6::Svg
    Qt6::Network Qt6::Concurrent QCustomPlotQt6::QCustomPlotQt6 PRIVATE fivebar_warnings)
endif()
# The version and application id the studio announces (the top CMakeLists.txt), on one file only.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/studio_app.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  FIVEBAR_VERSION="${PROJECT_VERSION}" FIVEBAR_APP_ID="${FIVEBAR_APP_ID}")
