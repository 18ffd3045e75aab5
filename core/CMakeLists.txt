add_library(tnav_core
  src/adjust.cpp
  src/batch.cpp
  src/batch_scalar.cpp
  src/batch_simd.cpp
  src/bias_track.cpp
  src/calibrate.cpp
  src/calibrate_geometry.cpp
  src/self_calibrate.cpp
  src/calibration.cpp
  src/command_line.cpp
  src/crs.cpp
  src/geodesy.cpp
  src/geoid.cpp
  src/grid.cpp
  src/inverse.cpp
  src/named_target.cpp
  src/io/csv.cpp
  src/io/gpsd.cpp
  src/io/nmea.cpp
  src/io/nmea_fields.cpp
  src/io/nmea_framing.cpp
  src/pairs.cpp
  src/parse.cpp
  src/positioning.cpp
  src/random.cpp
  src/shot.cpp
  src/shot_sigma.cpp
  src/terrain.cpp
  src/sighting.cpp
  src/time.cpp
  src/track.cpp
  src/uncertainty.cpp
  src/validate.cpp
)
add_library(tnav::core ALIAS tnav_core)
# The geoid model (geoid.cpp) and the coordinate reference systems (crs.cpp) are PROJ's (Debian's libproj-dev, proj-data).
find_package(PROJ CONFIG REQUIRED)
target_include_directories(tnav_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# foreach_target.h re-includes HWY_TARGET_INCLUDE ("batch_simd.cpp") from the include path.
target_include_directories(tnav_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tnav_core
  PUBLIC Eigen3::Eigen
  PRIVATE tnav::options GeographicLib::GeographicLib fmt::fmt hwy::hwy PROJ::proj nlohmann_json::nlohmann_json)
# batch_simd.cpp is compiled once per instruction set by Highway's foreach_target.h (target
# attributes per pass, so the default build stays portable: no -march flag). It needs no
# -ffast-math: Highway's Sin, Cos and Atan are accurate to 3 ulp with strict IEEE arithmetic.
