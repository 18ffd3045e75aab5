# tnav snapshot of two projects in one picture: a survey simulated by tnav (seed 1, imported with its
# reference points and calibrated) and a small survey 600 m away written here, with a target of the
# same name (T01). The picture (top view) must match its baseline: each session's observer, targets,
# lines of sight and track in its own colour, one legend entry per session ("NAME (FILE)"), the info
# panel counting two sessions, T01 labelled with its session in both. The tolerance of
# image_compare.hpp (vtkImageDifference, no shift, no averaging, thresholded error at most 1).
set(dir ${OUT}/cli_sessions)
file(REMOVE_RECURSE ${dir})
file(MAKE_DIRECTORY ${dir})
function(tnav_ok)
  execute_process(COMMAND ${TNAV} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tnav ${ARGN} failed (${rc}): ${out}${err}")
  endif()
  message(STATUS "tnav ${ARGN}: ${out}")
endfunction()

tnav_ok(simulate survey --out ${dir}/sim)
tnav_ok(new ${dir}/valley.gpkg)
tnav_ok(import ${dir}/valley.gpkg ${dir}/sim/obs.csv --references ${dir}/sim/ref.csv --session morning)
tnav_ok(calibrate ${dir}/valley.gpkg --session morning --estimate scale,offset)
file(WRITE ${dir}/ridge.csv "time,kind,name,lat,lon,h,heading,pitch,roll,range
2026-12-14T12:00:00.000Z,target,T01,45.004,126.006,205,30,1.0,0,500
2026-12-14T12:00:10.000Z,target,B1,45.004,126.006,205,120,-0.5,0,800
2026-12-14T12:00:20.000Z,target,B2,45.004,126.006,205,200,0.8,0,650
2026-12-14T12:00:30.000Z,target,B2,45.004,126.006,205,200.02,0.81,0,650.3
2026-12-14T12:01:00.000Z,target,B3,45.0045,126.0065,206,250,0.2,0,420
")
tnav_ok(new ${dir}/ridge.gpkg)
tnav_ok(import ${dir}/ridge.gpkg ${dir}/ridge.csv --session ridge)
tnav_ok(snapshot ${dir}/valley.gpkg ${dir}/ridge.gpkg -o ${dir}/sessions_top.png --view top --size 800x640 -v)
execute_process(COMMAND ${COMPARE} ${dir}/sessions_top.png sessions_top_800.png
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${err}")
endif()
message(STATUS "${out}")
