# The demo's synthetic ground (tnav demo writes a height model and an image beside its project,
# which the project remembers): `tnav snapshot` of the demo project with no ground option draws
# them, from the south-west and from above, against baselines (tolerance: kImageThreshold).
file(REMOVE_RECURSE ${OUT}/demo_ground)
execute_process(COMMAND ${TNAV} demo --out ${OUT}/demo_ground --no-pictures
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "tnav demo failed (${rc}): ${out}${err}")
endif()
foreach(view IN ITEMS iso top)
  execute_process(COMMAND ${TNAV} snapshot ${OUT}/demo_ground/demo.gpkg -o ${OUT}/cli_demo_ground_${view}.png
      --size 640x400 --view ${view}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT err STREQUAL "")
    message(FATAL_ERROR "tnav snapshot of the demo (${view}) failed (${rc}): ${out}${err}")
  endif()
  execute_process(COMMAND ${COMPARE} ${OUT}/cli_demo_ground_${view}.png demo_ground_${view}_640.png
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${err}")
  endif()
endforeach()
file(REMOVE_RECURSE ${OUT}/demo_ground)
