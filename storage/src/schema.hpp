#pragma once
/// @file
/// The project's SQL: the GeoPackage 1.3 core tables and tnav's tables, as forward migrations.

#include "sqlite.hpp"

#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <optional>

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>
#include <string_view>

namespace tnav::storage::detail
{

/// The feature tables (PointZ, EPSG:4979) and the attribute tables tnav writes.
inline constexpr std::string_view kFeatureTables[] = {
  "targets", "shots", "tracks", "stations", "reference_points", "observer_positions"};
inline constexpr std::string_view kAttributeTables[] = {
  "sessions", "observations", "calibrations", "app_meta", "layer_styles", "deletions"};

/// The sensor model's columns (schema 3), on `sessions` (the model the session was imported with)
/// and on `calibrations` (the model after that calibration, `calibrated_model`; NULL for
/// calibrations stored before schema 3), in the order of `sensor_values`.
inline constexpr std::array<std::string_view, 14> kSensorColumns{"sensor_east_bias_m", "sensor_east_sigma_m",
  "sensor_north_bias_m", "sensor_north_sigma_m", "sensor_up_bias_m", "sensor_up_sigma_m", "sensor_heading_bias_deg",
  "sensor_heading_sigma_deg", "sensor_pitch_bias_deg", "sensor_pitch_sigma_deg", "sensor_range_bias_m",
  "sensor_range_sigma_m", "sensor_range_bias_fraction", "sensor_range_sigma_fraction"};

/// The 1-sigma a device stream reported for a shot (schema 4), on `observations`, in the order of
/// ShotSigma's members; NULL where the stream said nothing.
inline constexpr std::array<std::string_view, 5> kReportedSigmaColumns{"reported_sigma_east_m",
  "reported_sigma_north_m", "reported_sigma_up_m", "reported_sigma_heading_deg", "reported_sigma_pitch_deg"};

/// The model's 14 values in the order of kSensorColumns, and back.
[[nodiscard]] std::array<double, 14> sensor_values(const SensorModel& model);
[[nodiscard]] SensorModel sensor_model_of(const std::array<double, 14>& values);

/// `prefix` + each sensor column, comma-separated (for SELECT and INSERT lists).
[[nodiscard]] std::string sensor_column_list(std::string_view prefix = {});

/// Applies the migrations that take a file at schema `from` (0: an empty file) to kSchemaVersion
/// inside the caller's transaction, and records it in app_meta. Older schemas are only read
/// (a read-only open); nothing writes them.
void migrate(Connection& db, int from);

/// The GeoPackage R-tree index of `table`'s `geom` (virtual table, filled, and its triggers),
/// registered in gpkg_extensions.
void create_rtree(Connection& db, std::string_view table);

/// One entry of a layer's R-tree: a row's fid and the bounds of its geometry (degrees).
struct RtreeEntry
{
  std::int64_t fid = 0;
  double min_x = 0;
  double max_x = 0;
  double min_y = 0;
  double max_y = 0;
};

/// An R-tree whose insert trigger a bulk write took away: its table, the last fid before, and
/// the entries of the rows the write added when it knows them all (`known`), so that packing
/// the tree does not read them back.
struct DeferredRtree
{
  std::string table;
  std::int64_t after = 0;
  std::vector<RtreeEntry> added;
  bool known = false;
};
/// For a bulk write inside the caller's transaction: drops the R-tree insert trigger of each of
/// `tables` that has one (one trigger a row costs five times what one INSERT ... SELECT does).
[[nodiscard]] std::vector<DeferredRtree> defer_rtree_inserts(Connection& db, std::span<const std::string_view> tables);
/// Indexes the rows written since and puts each trigger back, as create_rtree made it. A tree is
/// packed from `added` and its older rows when `known` and the table's last fid is the last of
/// `added` (rows none of which was deleted since, with fids after `after` in increasing order);
/// else from the table's rows.
void resume_rtree_inserts(Connection& db, std::span<const DeferredRtree> deferred);
/// Rebuilds the R-tree index of `table`'s `geom` in one pass (sort-tile-recursive packing, written
/// straight into the tables behind SQLite's rtree module; rtree_pack.cpp) from the table's rows
/// with a fid up to `read_up_to` (all by default) and the entries `more` (rows after those).
void pack_rtree(Connection& db, std::string_view table,
  std::int64_t read_up_to = std::numeric_limits<std::int64_t>::max(), std::span<const RtreeEntry> more = {});

/// Registers ST_IsEmpty, ST_MinX, ST_MaxX, ST_MinY, ST_MaxY, ST_MinZ, ST_MaxZ, ST_SRID and
/// ST_GeometryType on the connection (GDAL's R-tree triggers call the first five).
void register_sql_functions(Connection& db);

/// Sets `last_change` of a gpkg_contents row to now, and for a feature table its extent to the
/// bounds of its geometries (NULL when it has none), as GDAL does. `table` is one of the fixed
/// names above, never user input.
void touch_contents(Connection& db, std::string_view table);

/// Longitude and latitude bounds of rows added to a feature table (degrees).
struct Bounds
{
  double min_x = 0;
  double max_x = 0;
  double min_y = 0;
  double max_y = 0;
  bool empty = true;

  void add(double x, double y);
};

/// As touch_contents after rows within `added` were inserted (and none deleted or moved): the
/// extent grows to include them, without reading the table.
void touch_contents_added(Connection& db, std::string_view table, const Bounds& added);

/// Records the project's CRS (or removes it) in app_meta and gpkg_spatial_ref_sys, inside the
/// caller's transaction (project_crs.cpp).
void write_project_crs(Connection& db, const std::optional<ProjectCrs>& crs);

} // namespace tnav::storage::detail
