# Included by ctest after the discovered rendering tests (tests/viz/CMakeLists.txt): their
# environment. llvmpipe in software, as the baselines were made; under the sanitizer, no leak check
# (LeakSanitizer's tracer crashes now and then stopping llvmpipe's threads at exit, after the test
# passed); the address and undefined-behaviour checks stay on.
if(tnav_viz_tests_TESTS)
  set_tests_properties(${tnav_viz_tests_TESTS} PROPERTIES
    ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1" LABELS "viz;render" TIMEOUT 300)
endif()
