# tnav snapshot of the demo CSV, compared with the library test's baseline; then the errors.
execute_process(COMMAND ${TNAV} snapshot ${DATA}/demo_session.csv -o ${OUT}/cli_demo_iso.png -v
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "tnav snapshot failed (${rc}): ${out}${err}")
endif()
message(STATUS "${out}")
execute_process(COMMAND ${COMPARE} ${OUT}/cli_demo_iso.png demo_iso.png RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${err}")
endif()
# A project file that is not there: exit 1, naming it (cli_snapshot_project.cmake has the rest).
execute_process(COMMAND ${TNAV} snapshot survey.gpkg -o ${OUT}/x.png RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "tnav: error: survey.gpkg: no such project file")
  message(FATAL_ERROR "snapshot survey.gpkg: exit ${rc}, '${err}'")
endif()
execute_process(COMMAND ${TNAV} snapshot ${DATA}/demo_session.csv -o ${OUT}/x.png --view front
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--view: 'front' is not a view")
  message(FATAL_ERROR "snapshot --view front: exit ${rc}, '${err}'")
endif()
execute_process(COMMAND ${TNAV} snapshot ${DATA}/demo_session.csv -o ${OUT}/x.png --size 12x
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--size: '12x' is not a picture size")
  message(FATAL_ERROR "snapshot --size 12x: exit ${rc}, '${err}'")
endif()
execute_process(COMMAND ${TNAV} snapshot ${DATA}/demo_session.csv -o /nonexistent-tnav/x.png
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "does not exist")
  message(FATAL_ERROR "snapshot to a missing folder: exit ${rc}, '${err}'")
endif()
# tnav view without a display: a clear error, exit 1, never VTK's abort().
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY ${TNAV} view ${DATA}/demo_session.csv
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "tnav: error: cannot open a window: no X display answers")
  message(FATAL_ERROR "view without a display: exit ${rc}, '${err}'")
endif()
