# One INTERFACE target carries the project-wide compile options, so no global flag is mutated.
add_library(tnav_options INTERFACE)
add_library(tnav::options ALIAS tnav_options)
target_compile_features(tnav_options INTERFACE cxx_std_20)
target_compile_options(tnav_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wfloat-conversion)
# GCC 12 at -O2/-O3 reports a false -Wrestrict inside std::string's char_traits::copy for ordinary
# string assignments and concatenations (GCC bug 105651, fixed in GCC 13).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(tnav_options INTERFACE -Wno-restrict)
endif()
if(TNAV_WARNINGS_AS_ERRORS)
  target_compile_options(tnav_options INTERFACE -Werror)
endif()

if(TNAV_SANITIZER STREQUAL "address-undefined")
  set(_tnav_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_options(tnav_options INTERFACE ${_tnav_san})
  target_link_options(tnav_options INTERFACE ${_tnav_san})
elseif(NOT TNAV_SANITIZER STREQUAL "none")
  message(FATAL_ERROR "TNAV_SANITIZER must be none or address-undefined, not '${TNAV_SANITIZER}'")
endif()

# libFuzzer builds (scripts/fuzz.sh): every target gets coverage instrumentation and ASan + UBSan;
# the fuzz targets themselves link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(TNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TNAV_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(NOT TNAV_SANITIZER STREQUAL "none")
    message(FATAL_ERROR "TNAV_FUZZ brings its own sanitizers: leave TNAV_SANITIZER at none")
  endif()
  set(_tnav_fuzz -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_options(tnav_options INTERFACE ${_tnav_fuzz})
  target_link_options(tnav_options INTERFACE -fsanitize=address,undefined)
endif()
