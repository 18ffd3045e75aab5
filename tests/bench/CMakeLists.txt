find_package(benchmark REQUIRED)

add_executable(tnav_bench_locate locate_bench.cpp)
target_link_libraries(tnav_bench_locate PRIVATE tnav::options tnav::core GeographicLib::GeographicLib benchmark::benchmark)

# A short run keeps the benchmark building and running; the figures come from a full run
# (docs/developer-guide.md, "Performance").
add_test(NAME bench.locate_smoke COMMAND tnav_bench_locate --benchmark_min_time=0.01 --n=20000)
set_tests_properties(bench.locate_smoke PROPERTIES LABELS bench)

add_executable(tnav_bench_montecarlo montecarlo_bench.cpp)
target_link_libraries(tnav_bench_montecarlo PRIVATE tnav::options tnav::simulation benchmark::benchmark)

# The uncertainty figures of one covariance (tnav::accuracy), docs/developer-guide.md "Performance".
add_executable(tnav_bench_accuracy accuracy_bench.cpp)
target_link_libraries(tnav_bench_accuracy PRIVATE tnav::options tnav::core benchmark::benchmark)
add_test(NAME bench.accuracy_smoke COMMAND tnav_bench_accuracy --benchmark_min_time=0.01)
set_tests_properties(bench.accuracy_smoke PROPERTIES LABELS bench)

find_package(SQLite3 REQUIRED)
add_executable(tnav_bench_import import_bench.cpp)
target_link_libraries(tnav_bench_import PRIVATE tnav::options tnav::storage SQLite::SQLite3 benchmark::benchmark)
add_test(NAME bench.import_smoke COMMAND tnav_bench_import --benchmark_min_time=0.01 --n=500
  --benchmark_filter=Import|Bare)
# It must print its summary: the ratio of the import to the bare insert of the rows it writes.
set_tests_properties(bench.import_smoke PROPERTIES LABELS bench
  PASS_REGULAR_EXPRESSION "import with uncertainty / bare insert of the rows an import writes")

# Scene build + render off-screen (EGL), and camera-move frames, for 1e3..1e5 targets
# (docs/developer-guide.md).
add_executable(tnav_bench_scene scene_bench.cpp)
target_link_libraries(tnav_bench_scene PRIVATE tnav::options tnav::viz_internal benchmark::benchmark fmt::fmt)
vtk_module_autoinit(TARGETS tnav_bench_scene MODULES ${VTK_LIBRARIES})
add_test(NAME bench.scene_smoke COMMAND tnav_bench_scene --max=1000)
set_tests_properties(bench.scene_smoke PROPERTIES LABELS "bench;viz" ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1;TNAV_OFFSCREEN=egl")

# One shot stored as the survey shell stores it, in a session of 1e2 and of N observations
# (docs/developer-guide.md, "Performance"). The smoke run uses a small N and must print the ratio.
add_executable(tnav_bench_survey survey_bench.cpp)
target_link_libraries(tnav_bench_survey PRIVATE tnav::options tnav::storage benchmark::benchmark)
add_test(NAME bench.survey_smoke COMMAND tnav_bench_survey --benchmark_min_time=0.01 --n=2000)
set_tests_properties(bench.survey_smoke PROPERTIES LABELS bench
  PASS_REGULAR_EXPRESSION "BM_SurveyShot +[0-9.]+ +[0-9.]+ +ratio [0-9.]+")

# Frame time over a 1000 x 1000 height model and a 4096 x 4096 image (docs/developer-guide.md,
# "Performance"). Built with the tests, not run by ctest: its figures come from a run by hand
# (LP_NUM_THREADS=0 tnav_bench_ground).
find_package(GDAL CONFIG REQUIRED)
add_executable(tnav_bench_ground ground_bench.cpp)
target_link_libraries(tnav_bench_ground PRIVATE tnav::options tnav::ops tnav::viz_internal GDAL::GDAL benchmark::benchmark fmt::fmt)
vtk_module_autoinit(TARGETS tnav_bench_ground MODULES ${VTK_LIBRARIES})
