# libFuzzer targets, one per parser (scripts/fuzz.sh builds and runs them). Clang only: the
# project-wide options (cmake/TnavOptions.cmake) instrument tnav_core for coverage and with
# AddressSanitizer + UndefinedBehaviorSanitizer when TNAV_FUZZ is on; these link libFuzzer's main.
foreach(name nmea gpsd observations_csv references_csv shell_words)
  add_executable(tnav_fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(tnav_fuzz_${name} PRIVATE tnav::options tnav::core)
  target_link_options(tnav_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
