# tnav snapshot of a project file end to end: a survey simulated by tnav (seed 1), put into a new
# project, imported with its reference points, calibrated, then rendered from the project and
# compared with the baselines (the tolerance of image_compare.hpp: vtkImageDifference, no shift,
# no averaging, thresholded error at most 1). Then the errors: an unknown session, several
# sessions without --session, a file that is not a project. Then two projects in one picture.
# Last, the plots of tnav simulate paper against theirs.
set(dir ${OUT}/cli_project)
file(REMOVE_RECURSE ${dir})
file(MAKE_DIRECTORY ${dir})
function(tnav_ok)
  execute_process(COMMAND ${TNAV} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "tnav ${ARGN} failed (${rc}): ${out}${err}")
  endif()
  message(STATUS "tnav ${ARGN}: ${out}")
endfunction()
# tnav_fails(EXIT REGEX args...): exits EXIT with REGEX in its standard error.
function(tnav_fails code regex)
  execute_process(COMMAND ${TNAV} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL ${code} OR NOT err MATCHES "${regex}")
    message(FATAL_ERROR "tnav ${ARGN}: exit ${rc} (expected ${code}), '${err}' (expected '${regex}')")
  endif()
endfunction()
function(compare render baseline)
  execute_process(COMMAND ${COMPARE} ${render} ${baseline} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${err}")
  endif()
  message(STATUS "${out}")
endfunction()

tnav_ok(simulate survey --out ${dir}/sim)
tnav_ok(new ${dir}/survey.gpkg)
tnav_ok(import ${dir}/survey.gpkg ${dir}/sim/obs.csv --references ${dir}/sim/ref.csv --session morning)
tnav_ok(calibrate ${dir}/survey.gpkg --session morning --estimate scale,offset)
# One session: it is the default.
tnav_ok(snapshot ${dir}/survey.gpkg -o ${dir}/project_iso_ellipsoids.png --ellipsoids -v)
compare(${dir}/project_iso_ellipsoids.png project_iso_ellipsoids.png)
tnav_ok(snapshot ${dir}/survey.gpkg -o ${dir}/project_top_raw.png --session morning --view top --raw -v)
compare(${dir}/project_top_raw.png project_top_raw.png)

tnav_fails(1 "no session named .evening. \\(expected one of: .morning.\\)" snapshot ${dir}/survey.gpkg -o ${dir}/x.png --session evening)
tnav_ok(import ${dir}/survey.gpkg ${dir}/sim/obs.csv --session afternoon)
tnav_fails(2 "the project has 2 sessions \\('morning', 'afternoon'\\): choose one with --session S"
  snapshot ${dir}/survey.gpkg -o ${dir}/x.png)
tnav_fails(2 "the project has 2 sessions" view ${dir}/survey.gpkg)
tnav_fails(2 "--references: .* keeps its own reference points"
  snapshot ${dir}/survey.gpkg -o ${dir}/x.png --session morning --references ${dir}/sim/ref.csv)
file(WRITE ${dir}/notes.gpkg "these are notes, not a project\n")
tnav_fails(1 "notes.gpkg" snapshot ${dir}/notes.gpkg -o ${dir}/x.png)
tnav_fails(1 "missing.gpkg" snapshot ${dir}/missing.gpkg -o ${dir}/x.png)
tnav_ok(new ${dir}/empty.gpkg)
tnav_fails(1 "the project has no session yet" snapshot ${dir}/empty.gpkg -o ${dir}/x.png)
if(EXISTS ${dir}/x.png)
  message(FATAL_ERROR "a failed snapshot left ${dir}/x.png")
endif()

# Two projects in one picture: the survey's morning (its afternoon left out by --session) and a
# small survey 600 m away written here, with a target of the same name (T01). Each session's
# observer, targets, lines of sight and track in its own colour, one legend entry per session
# ("NAME (FILE)"), the info panel counting two sessions, T01 labelled with its session in both.
file(WRITE ${dir}/ridge.csv "time,kind,name,lat,lon,h,heading,pitch,roll,range
2026-12-14T12:00:00.000Z,target,T01,45.004,126.006,205,30,1.0,0,500
2026-12-14T12:00:10.000Z,target,B1,45.004,126.006,205,120,-0.5,0,800
2026-12-14T12:00:20.000Z,target,B2,45.004,126.006,205,200,0.8,0,650
2026-12-14T12:00:30.000Z,target,B2,45.004,126.006,205,200.02,0.81,0,650.3
2026-12-14T12:01:00.000Z,target,B3,45.0045,126.0065,206,250,0.2,0,420
")
tnav_ok(new ${dir}/ridge.gpkg)
tnav_ok(import ${dir}/ridge.gpkg ${dir}/ridge.csv --session ridge)
tnav_ok(snapshot ${dir}/survey.gpkg ${dir}/ridge.gpkg --session morning --session ridge -o ${dir}/sessions_top.png
  --view top --size 800x640 -v)
compare(${dir}/sessions_top.png sessions_top_800.png)
tnav_fails(1 "ridge.gpkg: none of the sessions named by --session \\('morning'\\)"
  snapshot ${dir}/survey.gpkg ${dir}/ridge.gpkg --session morning -o ${dir}/x.png)
if(EXISTS ${dir}/x.png)
  message(FATAL_ERROR "a failed snapshot left ${dir}/x.png")
endif()

# tnav simulate paper's plots (deterministic for the default seed), against baselines.
tnav_ok(simulate paper --out ${dir}/paper --trials 10 --plot-size 800x520)
foreach(fig fig3 fig4 fig4_pitch fig5)
  compare(${dir}/paper/${fig}.png paper_${fig}_800.png)
endforeach()
