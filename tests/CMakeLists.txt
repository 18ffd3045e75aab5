find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per library (core, storage, ops; viz in viz/); each test case is its own CTest test.
add_executable(tnav_core_tests
  core/adjust_test.cpp
  core/batch_test.cpp
  core/calibrate_test.cpp
  core/calibration_test.cpp
  core/self_calibrate_test.cpp
  core/crs_test.cpp
  core/csv_test.cpp
  core/geodesy_test.cpp
  core/geoid_test.cpp
  core/grid_test.cpp
  core/inverse_test.cpp
  core/nmea_test.cpp
  core/gpsd_test.cpp
  core/pairs_test.cpp
  core/parse_test.cpp
  core/positioning_test.cpp
  core/random_test.cpp
  core/shot_test.cpp
  core/terrain_test.cpp
  core/simulation_test.cpp
  core/track_test.cpp
  core/uncertainty_test.cpp
)
# hwy: batch_test.cpp forces the SIMD kernel onto each instruction set Highway compiled.
# PROJ: geoid_test.cpp checks the geoid against PROJ's own transformation.
find_package(PROJ CONFIG REQUIRED)
target_link_libraries(tnav_core_tests PRIVATE tnav::options tnav::core tnav::simulation GeographicLib::GeographicLib hwy::hwy PROJ::proj nlohmann_json::nlohmann_json GTest::gtest_main)
# The device-log corpus (tests/data/nmea, written by its make_corpus.py) that nmea_test.cpp reads.
target_compile_definitions(tnav_core_tests PRIVATE TNAV_NMEA_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/data/nmea")
gtest_discover_tests(tnav_core_tests TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)

find_package(SQLite3 REQUIRED)
add_executable(tnav_storage_tests
  storage/deletion_test.cpp
  storage/geometry_test.cpp
  storage/migration_test.cpp
  storage/named_stream_test.cpp
  storage/project_test.cpp
  storage/schema_guard_test.cpp
  storage/sqlite_test.cpp
  storage/survey_test.cpp
  storage/tables_test.cpp
)
target_link_libraries(tnav_storage_tests PRIVATE tnav::options tnav::storage SQLite::SQLite3 GTest::gtest_main)
# sqlite_test.cpp tests the storage library's private SQLite wrappers.
target_include_directories(tnav_storage_tests PRIVATE ${PROJECT_SOURCE_DIR}/storage/src)
# Project files of the older schemas, as SQL (the migration tests load them).
target_compile_definitions(tnav_storage_tests PRIVATE TNAV_STORAGE_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/storage/fixtures")
gtest_discover_tests(tnav_storage_tests TEST_PREFIX "storage." DISCOVERY_TIMEOUT 60)

add_executable(tnav_ops_tests
  ops/command_test.cpp
  ops/ground_test.cpp
  ops/write_file_test.cpp
)
find_package(GDAL CONFIG REQUIRED)
target_link_libraries(tnav_ops_tests PRIVATE tnav::options tnav::ops GDAL::GDAL GTest::gtest_main)
gtest_discover_tests(tnav_ops_tests TEST_PREFIX "ops." DISCOVERY_TIMEOUT 60)

add_subdirectory(cli)
add_subdirectory(viz)

if(TNAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
