cmake_minimum_required(VERSION 3.25)
project(fivebar_studio VERSION 0.1.0 LANGUAGES C CXX)

# FIVEBAR Anti-Windup Studio: see README.md.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FIVEBAR_CORE_ONLY "Build only the Qt-free core, its tests and the command line tool" OFF)
option(FIVEBAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FIVEBAR_BENCH "Build the fivebar-bench Google Benchmark executable" ON)
option(FIVEBAR_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FIVEBAR_INSTALL_DATA
  "Install the desktop entry, icons, man pages, presets, lessons (cmake/Install.cmake)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Warnings)
include(Sanitizers)
include(Dependencies)
include(EmbedFile)

# The studio's application id: the desktop entry, the AppStream metainfo and the icon are named
# after it, and the studio announces it (QGuiApplication::setDesktopFileName).
set(FIVEBAR_APP_ID io.github.fivebar.Studio)

enable_testing()
add_subdirectory(core)
if(NOT FIVEBAR_CORE_ONLY)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
add_subdirectory(tests)
if(FIVEBAR_BENCH)
  add_subdirectory(bench)
endif()
include(Install)
