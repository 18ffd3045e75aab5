# CLI tests run the real executable from Python (Debian's /usr/bin/python3, which has pymap3d).
find_program(TNAV_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TNAV_PYTHON3)
  find_program(TNAV_PYTHON3 NAMES python3 REQUIRED)
endif()

function(tnav_cli_test name script)
  add_test(NAME cli.${name} COMMAND ${TNAV_PYTHON3} -m unittest -v ${script})
  set_tests_properties(cli.${name} PROPERTIES
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    # LIBGL_ALWAYS_SOFTWARE: simulate paper renders its plots off-screen (EGL, Mesa's llvmpipe).
    ENVIRONMENT "TNAV=$<TARGET_FILE:tnav>;PYTHONDONTWRITEBYTECODE=1;LIBGL_ALWAYS_SOFTWARE=1"
    LABELS cli TIMEOUT 600)
endfunction()

tnav_cli_test(contract test_contract.py)
tnav_cli_test(errors test_errors.py)
tnav_cli_test(pymap3d test_pymap3d.py)
tnav_cli_test(bench test_bench.py)
tnav_cli_test(simulate test_simulate.py)
tnav_cli_test(calibrate test_calibrate.py)
tnav_cli_test(calibrate_track test_calibrate_track.py)
tnav_cli_test(project test_project.py)
tnav_cli_test(project_errors test_project_errors.py)
tnav_cli_test(crash test_crash.py)
tnav_cli_test(nmea test_nmea.py)
tnav_cli_test(gpsd test_gpsd.py)
tnav_cli_test(qgis test_qgis.py)
tnav_cli_test(demo test_demo.py)
tnav_cli_test(survey test_survey.py)
tnav_cli_test(tracks test_tracks.py)
tnav_cli_test(named_targets test_named_targets.py)
tnav_cli_test(consistency test_consistency.py)
tnav_cli_test(docs test_docs.py)
tnav_cli_test(shell_help test_shell_help.py)
tnav_cli_test(operations test_operations.py)
tnav_cli_test(hostile test_hostile.py)
tnav_cli_test(report test_report.py)
tnav_cli_test(calibrate_self test_calibrate_self.py)
tnav_cli_test(calibrate_stations test_calibrate_stations.py)
tnav_cli_test(merge test_merge.py)
tnav_cli_test(crs test_crs.py)
tnav_cli_test(crs_units test_crs_units.py)
tnav_cli_test(view_sessions test_view_sessions.py)

# The installed tool (cmake --install into a temporary prefix: the binary, its man pages, the
# examples of the docs run as written) and the .deb that cpack makes: label install, so that
# `ctest -LE install` leaves them out.
tnav_cli_test(install test_install.py)
set_tests_properties(cli.install PROPERTIES LABELS "cli;install"
  ENVIRONMENT "TNAV=$<TARGET_FILE:tnav>;PYTHONDONTWRITEBYTECODE=1;LIBGL_ALWAYS_SOFTWARE=1;TNAV_BUILD_DIR=${CMAKE_BINARY_DIR};CMAKE=${CMAKE_COMMAND}")
# Cursor-on-Target: the data package and the events against tests/data/cot/event.xsd (xmllint),
# and cot-send to loopback listeners (UDP multicast and unicast, TCP with a restart, TLS).
tnav_cli_test(cot test_cot.py)
tnav_cli_test(cot_send test_cot_send.py)
tnav_cli_test(survey_cot test_survey_cot.py)
# tnav push and pull against a throwaway PostgreSQL + PostGIS server the test starts (a Unix socket only).
tnav_cli_test(pg test_pg.py)
tnav_cli_test(crs_session test_crs_session.py)
tnav_cli_test(ground test_ground.py)
