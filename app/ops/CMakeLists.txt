# tnav_ops: the operations both front-ends run (the subcommands, cli.cpp and cmd_*.cpp, and the
# survey shell): one implementation each, between the libraries and the front-ends. It hands the
# storage library's rows to viz as core values (viz does not know SQLite, storage does not know VTK).
add_library(tnav_ops STATIC
  src/calibration_report.cpp
  src/measure_report.cpp
  src/calibrate.cpp
  src/self_calibrate.cpp
  src/command.cpp
  src/crs_output.cpp
  src/cot_send.cpp
  src/edit.cpp
  src/export.cpp
  src/ground.cpp
  src/measure.cpp
  src/merge.cpp
  src/output.cpp
  src/pg.cpp
  src/project_io.cpp
  src/report.cpp
  src/scene_source.cpp
  src/sensor_options.cpp
  src/snapshot.cpp
  src/svg_plot.cpp
  src/targets.cpp
  src/write_file.cpp
)
add_library(tnav::ops ALIAS tnav_ops)
# OpenSSL (libssl-dev): the report's SHA-256 of the project file and its base64 images (libcrypto),
# cot-send's tls:// with a client certificate, PEM or PKCS#12 (libssl).
find_package(OpenSSL REQUIRED)
# GDAL: the terrain and imagery under a scene (ground.cpp), any raster format it reads.
find_package(GDAL CONFIG REQUIRED)
# libpq (libpq-dev): tnav push and pull (pg.cpp).
find_package(PostgreSQL REQUIRED)
target_include_directories(tnav_ops PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnav_ops
  PUBLIC tnav::core tnav::storage tnav::viz CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE tnav::options fmt::fmt OpenSSL::Crypto OpenSSL::SSL GDAL::GDAL PostgreSQL::PostgreSQL)
