# Debian's libgeographiclib-dev 2.1 ships only a FindGeographicLib.cmake module (under
# /usr/share/cmake/geographiclib), which sets variables and defines no imported target.
# Use that module, then wrap its result once here as GeographicLib::GeographicLib.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib QUIET MODULE)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(GeographicLibTarget
  REQUIRED_VARS GeographicLib_LIBRARIES GeographicLib_INCLUDE_DIRS)

if(GeographicLibTarget_FOUND AND NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
  list(GET GeographicLib_LIBRARIES 0 _tnav_geographiclib_lib)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    IMPORTED_LOCATION "${_tnav_geographiclib_lib}"
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}")
  unset(_tnav_geographiclib_lib)
endif()
