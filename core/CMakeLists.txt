add_library(tnav_core
  src/calibrate.cpp
  src/calibration.cpp
  src/csv.cpp
  src/geodesy.cpp
  src/grid.cpp
  src/inverse.cpp
  src/nmea.cpp
  src/nmea_simulation.cpp
  src/parse.cpp
  src/positioning.cpp
  src/simulation.cpp
  src/track.cpp
  src/uncertainty.cpp
)
add_library(tnav::core ALIAS tnav_core)
target_include_directories(tnav_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnav_core
  PUBLIC Eigen3::Eigen
  PRIVATE tnav::options GeographicLib::GeographicLib fmt::fmt)
