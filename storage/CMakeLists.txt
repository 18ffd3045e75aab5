find_package(SQLite3 3.35 REQUIRED)

add_library(tnav_storage
  src/create_beside.cpp
  src/deletions.cpp
  src/derive.cpp
  src/export.cpp
  src/geometry.cpp
  src/import.cpp
  src/merge.cpp
  src/named_stream.cpp
  src/project.cpp
  src/project_crs.cpp
  src/rtree_pack.cpp
  src/schema.cpp
  src/schema_guard.cpp
  src/sqlite.cpp
)
add_library(tnav::storage ALIAS tnav_storage)
target_include_directories(tnav_storage PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# minizip (Debian's libminizip-dev): the TAK data package of the CoT export; OpenSSL's SHA-1: the
# name-based UUIDs of the CoT uids.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MINIZIP REQUIRED IMPORTED_TARGET minizip)
find_package(OpenSSL REQUIRED)
target_link_libraries(tnav_storage
  PUBLIC tnav::core
  PRIVATE tnav::options SQLite::SQLite3 fmt::fmt PkgConfig::MINIZIP OpenSSL::Crypto)
