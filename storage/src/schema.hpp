#pragma once
/// @file
/// The project's SQL: the GeoPackage 1.3 core tables and tnav's tables, as forward migrations.

#include "sqlite.hpp"

#include <string_view>

namespace tnav::storage::detail
{

/// The feature tables (PointZ, EPSG:4979) and the attribute tables tnav writes.
inline constexpr std::string_view kFeatureTables[] = {"targets", "reference_points", "observer_positions"};
inline constexpr std::string_view kAttributeTables[] = {"sessions", "observations", "calibrations", "app_meta"};

/// Applies the migrations that take a file at schema `from` to `to` (0 is an empty file) inside
/// the caller's transaction, and records `to` in app_meta.
void migrate(Connection& db, int from, int to);

/// Registers ST_IsEmpty, ST_MinX, ST_MaxX, ST_MinY, ST_MaxY, ST_MinZ, ST_MaxZ, ST_SRID and
/// ST_GeometryType on the connection (GDAL's R-tree triggers call the first five).
void register_sql_functions(Connection& db);

/// Sets `last_change` of a gpkg_contents row to now, and for a feature table its extent to the
/// bounds of its geometries (NULL when it has none), as GDAL does. `table` is one of the fixed
/// names above, never user input.
void touch_contents(Connection& db, std::string_view table);

} // namespace tnav::storage::detail
