cmake_minimum_required(VERSION 3.25)
# C as well as C++: Debian's VTK 9.1 config links MPI::MPI_C, which needs the C language.
project(tnav VERSION 0.1.0 DESCRIPTION "Positioning of sensorless targets from a GNSS/INS and a laser range finder" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

option(TNAV_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(TNAV_SANITIZER "none" CACHE STRING "Sanitizers to build with: none or address-undefined")
set_property(CACHE TNAV_SANITIZER PROPERTY STRINGS none address-undefined)
option(BUILD_TESTING "Build the tests" ON)
option(TNAV_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TNAV_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; see scripts/fuzz.sh)" OFF)

find_program(TNAV_CCACHE ccache)
if(TNAV_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER "${TNAV_CCACHE}")
  set(CMAKE_CXX_COMPILER_LAUNCHER "${TNAV_CCACHE}")
endif()

include(TnavOptions)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLibTarget REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
# Highway (libhwy-dev): SIMD with run-time dispatch, and its contrib/math for the batch kernel.
find_package(hwy 1.0 REQUIRED)
# viz: the VTK components the scene, charts, picking and the rendering tests use,
# EGL for off-screen rendering without an X server, X11 to probe for a display before VTK would.
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel FiltersCore FiltersSources RenderingCore RenderingUI RenderingOpenGL2
  RenderingFreeType RenderingAnnotation RenderingLabel RenderingContext2D RenderingContextOpenGL2
  ChartsCore ViewsContext2D InteractionStyle InteractionWidgets IOImage ImagingCore)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(X11 REQUIRED)

add_subdirectory(core)
add_subdirectory(storage)
add_subdirectory(viz)
if(TNAV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(app)

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()

# The Debian package (`cpack` in the build directory, or scripts/package-test.sh): tnav_VERSION_ARCH.deb
# whose Depends dpkg-shlibdeps computes from the binary's shared libraries, plus the data and drivers
# it loads at run time that no library names: proj-data (the EGM96 geoid grid) and Mesa's EGL and
# DRI drivers (off-screen rendering of snapshot, simulate paper and demo).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME tnav)
set(CPACK_PACKAGE_VENDOR "The tnav developers")
set(CPACK_PACKAGE_CONTACT "The tnav developers <tnav@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "proj-data, libegl-mesa0, libgl1-mesa-dri")
set(CPACK_STRIP_FILES ON)
include(CPack)
