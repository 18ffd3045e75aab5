# Rendering, interaction and plot tests of tnav_viz. They render off-screen through EGL (no X
# server); the window tests run under xvfb-run. LIBGL_ALWAYS_SOFTWARE pins Mesa's llvmpipe so the
# pixels match the baselines on machines with a GPU too.
set(_viz_dirs
  TNAV_VIZ_BASELINE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/baselines"
  TNAV_VIZ_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  TNAV_VIZ_OUTPUT_DIR="${CMAKE_BINARY_DIR}/Testing/Temporary")
# Mesa's llvmpipe and fontconfig keep process-lifetime allocations that LeakSanitizer reports;
# the suppressions name only those libraries (see lsan.supp). Under the sanitizer the rendering
# tests run without the leak check itself: LeakSanitizer's tracer crashes now and then (signal 11,
# after the test passed) while it stops llvmpipe's threads at exit, in any test that rendered
# (seen in viz.survey_window_xvfb and viz.EglWindow); the address and undefined-behaviour checks
# stay on, and the leak check stays on for every other test. Without the sanitizer the variable is
# unused.
set(_viz_env "LIBGL_ALWAYS_SOFTWARE=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")

# The scene loading of the operations layer (CSV and project file, app/ops) is tested here too:
# tnav_ops links the storage library beside viz, as the tnav executable does (viz itself does not
# know SQLite).
add_library(tnav_viz_testing STATIC image_compare.cpp)
target_include_directories(tnav_viz_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tnav_viz_testing PUBLIC ${_viz_dirs})
target_link_libraries(tnav_viz_testing PUBLIC tnav::options tnav::ops tnav::viz_internal tnav::storage fmt::fmt
  nlohmann_json::nlohmann_json GTest::gtest)
vtk_module_autoinit(TARGETS tnav_viz_testing MODULES ${VTK_LIBRARIES})

add_executable(tnav_viz_tests consistency_test.cpp egl_window_test.cpp plot_test.cpp project_scene_test.cpp scene_test.cpp viewer_test.cpp
  sessions_test.cpp)
target_link_libraries(tnav_viz_tests PRIVATE tnav_viz_testing tnav::simulation GTest::gtest_main)
vtk_module_autoinit(TARGETS tnav_viz_tests MODULES ${VTK_LIBRARIES})
gtest_discover_tests(tnav_viz_tests TEST_PREFIX "viz." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# Their environment and labels are set after the discovery (viz_gtest_env.cmake): gtest_discover_tests
# writes each item of a PROPERTIES list as a word of its own, so only the first variable of an
# ENVIRONMENT list reached the tests (LIBGL_ALWAYS_SOFTWARE, the one they have rendered with).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/viz_gtest_env.cmake)

add_executable(tnav_viz_window_tests window_test.cpp)
target_link_libraries(tnav_viz_window_tests PRIVATE tnav_viz_testing GTest::gtest_main)
vtk_module_autoinit(TARGETS tnav_viz_window_tests MODULES ${VTK_LIBRARIES})
find_program(TNAV_XVFB_RUN xvfb-run)
if(TNAV_XVFB_RUN)
  add_test(NAME viz.window_xvfb
    COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${TNAV_XVFB_RUN} -DTESTS=$<TARGET_FILE:tnav_viz_window_tests>
      -DARGS=--gtest_filter=-WindowEvents.* -P ${CMAKE_CURRENT_SOURCE_DIR}/xvfb_run.cmake)
  set_tests_properties(viz.window_xvfb PROPERTIES ENVIRONMENT "${_viz_env}" LABELS "viz;window" TIMEOUT 300
    # Alone: under a loaded parallel run it once failed (an Xvfb start race is the likely cause).
    RUN_SERIAL TRUE)
  # Navigation and declutter driven by real X events (xdotool) in the viewer's own event loop. In a
  # process of their own: VTK 9.1's X event loop crashed (in XNextEvent) when it ran after both
  # tests above in one process.
  add_test(NAME viz.window_events_xvfb
    COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${TNAV_XVFB_RUN} -DTESTS=$<TARGET_FILE:tnav_viz_window_tests>
      -DARGS=--gtest_filter=WindowEvents.* -P ${CMAKE_CURRENT_SOURCE_DIR}/xvfb_run.cmake)
  set_tests_properties(viz.window_events_xvfb PROPERTIES ENVIRONMENT "${_viz_env}" LABELS "viz;window" TIMEOUT 120
    RUN_SERIAL TRUE)
else()
  message(STATUS "xvfb-run not found: the viewer's window test is not registered (scripts/install-deps.sh installs it)")
endif()

# tnav snapshot end to end: the CLI's picture of the demo session against the same baseline as
# the library's, so the command and the API cannot drift apart.
add_executable(tnav_image_compare image_compare_main.cpp)
target_link_libraries(tnav_image_compare PRIVATE tnav_viz_testing)
add_test(NAME viz.cli_snapshot_demo
  COMMAND ${CMAKE_COMMAND} -DTNAV=$<TARGET_FILE:tnav> -DCOMPARE=$<TARGET_FILE:tnav_image_compare>
    -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data -DOUT=${CMAKE_BINARY_DIR}/Testing/Temporary
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_snapshot.cmake)
set_tests_properties(viz.cli_snapshot_demo PROPERTIES ENVIRONMENT "${_viz_env};TNAV_OFFSCREEN=egl" LABELS "viz;cli" TIMEOUT 300)

# tnav snapshot over terrain and imagery (GDAL rasters made by make_ground.py), against baselines.
find_program(TNAV_GDAL_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME viz.cli_snapshot_ground
  COMMAND ${CMAKE_COMMAND} -DTNAV=$<TARGET_FILE:tnav> -DCOMPARE=$<TARGET_FILE:tnav_image_compare>
    -DPYTHON=${TNAV_GDAL_PYTHON3} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/Testing/Temporary
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_ground.cmake)
set_tests_properties(viz.cli_snapshot_ground PROPERTIES ENVIRONMENT "${_viz_env};TNAV_OFFSCREEN=egl" LABELS "viz;cli" TIMEOUT 300)

# The demo's own ground (demo-dem.tif, demo-imagery.tif), remembered by its project, against baselines.
add_test(NAME viz.cli_snapshot_demo_ground
  COMMAND ${CMAKE_COMMAND} -DTNAV=$<TARGET_FILE:tnav> -DCOMPARE=$<TARGET_FILE:tnav_image_compare>
    -DOUT=${CMAKE_BINARY_DIR}/Testing/Temporary -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_demo_ground.cmake)
set_tests_properties(viz.cli_snapshot_demo_ground PROPERTIES ENVIRONMENT "${_viz_env};TNAV_OFFSCREEN=egl" LABELS "viz;cli" TIMEOUT 300)

# tnav survey with its live window under Xvfb: a shot typed in the shell shows in the window.
if(TNAV_XVFB_RUN)
  add_test(NAME viz.survey_window_xvfb
    COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${TNAV_XVFB_RUN} -DTESTS=${CMAKE_CURRENT_SOURCE_DIR}/survey_window_test.py
      -P ${CMAKE_CURRENT_SOURCE_DIR}/xvfb_run.cmake)
  # Without the leak check under the sanitizer, as every rendering test (_viz_env).
  set_tests_properties(viz.survey_window_xvfb PROPERTIES
    ENVIRONMENT "${_viz_env};TNAV=$<TARGET_FILE:tnav>;PYTHONDONTWRITEBYTECODE=1"
    LABELS "viz;window;survey" TIMEOUT 300 RUN_SERIAL TRUE)
endif()

# tnav snapshot of a project file (simulate survey, new, import, calibrate), against baselines;
# then its errors (unknown session, several sessions, not a project).
add_test(NAME viz.cli_snapshot_project
  COMMAND ${CMAKE_COMMAND} -DTNAV=$<TARGET_FILE:tnav> -DCOMPARE=$<TARGET_FILE:tnav_image_compare>
    -DOUT=${CMAKE_BINARY_DIR}/Testing/Temporary -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_snapshot_project.cmake)
set_tests_properties(viz.cli_snapshot_project PROPERTIES ENVIRONMENT "${_viz_env};TNAV_OFFSCREEN=egl"
  LABELS "viz;cli" TIMEOUT 300)
