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
# The sweep engine and the tuner of issue #18 (core/tune), when built: the studio uses them;
# until then its sweeps run through evaluateSet (ui/model/sweep_worker.cpp).
if(TARGET fivebar_ui AND EXISTS ${PROJECT_SOURCE_DIR}/core/tune/sweep.cpp)
  target_compile_definitions(fivebar_ui PRIVATE FIVEBAR_HAVE_RUN_SWEEP)
endif()
if(TARGET fivebar_ui AND EXISTS ${PROJECT_SOURCE_DIR}/core/tune/optimizer.cpp)
  target_compile_definitions(fivebar_ui PRIVATE FIVEBAR_HAVE_RUN_TUNE)
endif()
