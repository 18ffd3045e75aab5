# tnav_simulation: the paper's simulations (figures 3 to 5, the Monte Carlo behind them, the
# simulated survey of `tnav demo` and `tnav simulate`), the simulated device stream of
# `tnav simulate-log`, and the reference implementations `tnav bench` compares the batch kernel
# against (GeographicLib, pymap3d). It serves the front-ends, the tests and the benchmarks; the
# product's libraries (core, storage, viz) do not link it.
add_library(tnav_simulation
  src/kernel_bench.cpp
  src/nmea_simulation.cpp
  src/simulation.cpp
  src/self_calibration_study.cpp
)
add_library(tnav::simulation ALIAS tnav_simulation)
target_include_directories(tnav_simulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tnav_simulation
  PUBLIC tnav::core
  PRIVATE tnav::options GeographicLib::GeographicLib fmt::fmt)
