# Runs the window tests under xvfb-run. `xvfb-run -a` picks a free display number racily when other
# Xvfb servers start at the same moment (other test runs on a shared machine): when, and only when,
# Xvfb itself failed to start or its display could not be opened, try again (3 attempts); a failing
# test fails at once.
foreach(attempt 1 2 3)
  # -noreset: Xvfb otherwise resets when its last client disconnects, and a client connecting
  # during the reset (tnav probes the display, closes it, then opens its window) is refused.
  execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24 -noreset" ${TESTS} ${ARGS}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(rc EQUAL 0)
    return()
  endif()
  if(NOT "${out}${err}" MATCHES "Xvfb failed to start|already active|Cannot establish any listening sockets|the X display .* cannot be opened")
    message(FATAL_ERROR "the window tests failed (exit ${rc})")
  endif()
  message(STATUS "Xvfb did not start (attempt ${attempt}); trying again")
endforeach()
message(FATAL_ERROR "Xvfb did not start in 3 attempts")
