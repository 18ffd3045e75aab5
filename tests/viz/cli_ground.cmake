# tnav snapshot with the ground: a synthetic height model (geographic, EGM96 heights) and image
# (UTM 52N) under the demo session, both reprojected into the scene, against baselines; then the
# errors of the ground options.
execute_process(COMMAND ${PYTHON} ${SRC}/make_ground.py ${OUT}/ground_dem.tif ${OUT}/ground_image.tif
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "make_ground.py failed (${rc}): ${err}")
endif()
foreach(case IN ITEMS "terrain_imagery_iso;iso;--imagery;${OUT}/ground_image.tif"
                      "terrain_side;side;--terrain-heights;geoid")
  list(GET case 0 name)
  list(GET case 1 view)
  list(GET case 2 flag)
  list(GET case 3 value)
  execute_process(COMMAND ${TNAV} snapshot ${SRC}/data/demo_session.csv -o ${OUT}/cli_ground_${name}.png --size 640x400
      --view ${view} --terrain ${OUT}/ground_dem.tif ${flag} ${value}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tnav snapshot --terrain (${name}) failed (${rc}): ${out}${err}")
  endif()
  execute_process(COMMAND ${COMPARE} ${OUT}/cli_ground_${name}.png ground_${name}_640.png RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${err}")
  endif()
endforeach()
execute_process(COMMAND ${TNAV} snapshot ${SRC}/data/demo_session.csv -o ${OUT}/x.png --terrain ${OUT}/nope.tif
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 1 OR NOT err MATCHES "nope.tif: no such file")
  message(FATAL_ERROR "snapshot --terrain nope.tif: exit ${rc}, '${err}'")
endif()
execute_process(COMMAND ${TNAV} snapshot ${SRC}/data/demo_session.csv -o ${OUT}/x.png --terrain ${OUT}/ground_dem.tif
    --terrain-heights msl RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--terrain-heights: 'msl'")
  message(FATAL_ERROR "snapshot --terrain-heights msl: exit ${rc}, '${err}'")
endif()
