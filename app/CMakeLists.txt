add_subdirectory(simulation)
add_subdirectory(ops)

configure_file(src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/tnav/app/version.hpp @ONLY)

add_executable(tnav
  src/main.cpp
  src/cli.cpp
  src/cmd_bench.cpp
  src/cmd_calibrate.cpp
  src/cmd_cot_send.cpp
  src/cmd_crs.cpp
  src/cmd_delete.cpp
  src/cmd_demo.cpp
  src/cmd_export.cpp
  src/cmd_import.cpp
  src/cmd_inverse.cpp
  src/cmd_locate.cpp
  src/cmd_measure.cpp
  src/cmd_merge.cpp
  src/cmd_nmea.cpp
  src/cmd_pg.cpp
  src/cmd_new.cpp
  src/cmd_rename.cpp
  src/cmd_repair.cpp
  src/cmd_report.cpp
  src/cmd_sessions.cpp
  src/cmd_simulate.cpp
  src/cmd_survey.cpp
  src/cmd_snapshot.cpp
  src/cmd_targets.cpp
  src/cmd_view.cpp
  src/device_input.cpp
  src/net_source.cpp
  src/line_reader.cpp
  src/progress.cpp
  src/survey_shell.cpp
  src/survey_shots.cpp
)
# libedit (Debian's BSD line editor, readline-compatible API): the survey shell's line editing.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)
find_package(Threads REQUIRED)
target_include_directories(tnav PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(tnav PRIVATE tnav::options tnav::ops tnav::core tnav::simulation tnav::storage tnav::viz CLI11::CLI11
  fmt::fmt nlohmann_json::nlohmann_json PkgConfig::LIBEDIT Threads::Threads)

# Installed like any tool: PREFIX/bin/tnav (its libraries are static, the rest is Debian's shared
# libraries, so it runs from anywhere), one man page per subcommand made at build time from the
# built binary's own --help (cmake/man_pages.py), the example files of the README under
# PREFIX/share/tnav/examples. The .deb of CPack is in the top-level CMakeLists.txt.
include(GNUInstallDirs)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(TNAV_MAN_DIR ${CMAKE_CURRENT_BINARY_DIR}/man)
add_custom_command(OUTPUT ${TNAV_MAN_DIR}/tnav.1
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/man_pages.py $<TARGET_FILE:tnav> ${TNAV_MAN_DIR} ${PROJECT_VERSION}
  DEPENDS tnav ${PROJECT_SOURCE_DIR}/cmake/man_pages.py
  COMMENT "Man pages from tnav --help")
add_custom_target(tnav_man ALL DEPENDS ${TNAV_MAN_DIR}/tnav.1)
install(TARGETS tnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${TNAV_MAN_DIR}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1")
install(FILES ${PROJECT_SOURCE_DIR}/resources/example-observations.csv ${PROJECT_SOURCE_DIR}/resources/example-references.csv
  ${PROJECT_SOURCE_DIR}/resources/sample-survey.nmea DESTINATION ${CMAKE_INSTALL_DATADIR}/tnav/examples)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME copyright)
