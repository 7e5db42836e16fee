# The Qt-free core: Eigen + std + Bullet (behind the plant interface).
file(GLOB_RECURSE FIVEBAR_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB_RECURSE FIVEBAR_CORE_FUZZ CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*fuzz*.cpp)
if(FIVEBAR_CORE_FUZZ)
  list(REMOVE_ITEM FIVEBAR_CORE_SOURCES ${FIVEBAR_CORE_FUZZ})
endif()
add_library(fivebar_core STATIC ${FIVEBAR_CORE_SOURCES})
target_include_directories(fivebar_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fivebar_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PkgConfig::BULLET Threads::Threads
  PRIVATE fivebar_warnings)
find_package(OpenSSL REQUIRED)
target_link_libraries(fivebar_core PUBLIC OpenSSL::Crypto)
# The c export's reference implementation, a C file, embedded into core/io/export_c.cpp.
fivebar_embed_file(fivebar_core ${PROJECT_SOURCE_DIR}/resources/export/fivebar_aw_reference.c kFivebarAwReferenceC STRIP_THROUGH "the export starts on the next line")
target_link_libraries(fivebar_core PRIVATE yaml-cpp)
