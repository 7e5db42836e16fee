# Every dependency is a Debian 12 package; scripts/setup installs them.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# The ROS 2 parameter file's reader (core/io/export_yaml.cpp); its target is yaml-cpp (0.7).
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
# Bullet's double-precision build: plain find_package(Bullet) gives the float one.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
# Bullet's headers are third-party: mark them SYSTEM so our warnings stay ours.
set_target_properties(PkgConfig::BULLET PROPERTIES
  INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${BULLET_INCLUDE_DIRS}")
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)
if(FIVEBAR_BENCH)
  find_package(benchmark REQUIRED)
endif()
if(NOT FIVEBAR_CORE_ONLY)
  # PrintSupport must be found before QCustomPlotQt6.
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets PrintSupport Svg Network Test Concurrent)
  find_package(QCustomPlotQt6 REQUIRED)
endif()
