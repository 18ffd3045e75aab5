#include "schema.hpp"

#include <tnav/storage/geometry.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <string>

namespace tnav::storage::detail
{
namespace
{

// WKT2 of EPSG:4979 (gdalsrsinfo -o wkt2_2019 EPSG:4979, without its long USAGE list) and of
// EPSG:4326 as GDAL 3.6 writes them. 4979 has no WKT1 (PROJ: "WKT1 does not support Geographic 3D
// CRS"), hence 'undefined' in `definition` and the gpkg_crs_wkt extension.
constexpr std::string_view kWkt2_4979 =
  R"w(GEODCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,298.257223563,)w"
  R"w(LENGTHUNIT["metre",1]]],PRIMEM["Greenwich",0,ANGLEUNIT["degree",0.0174532925199433]],)w"
  R"w(CS[ellipsoidal,3],AXIS["geodetic latitude (Lat)",north,ORDER[1],ANGLEUNIT["degree",0.0174532925199433]],)w"
  R"w(AXIS["geodetic longitude (Lon)",east,ORDER[2],ANGLEUNIT["degree",0.0174532925199433]],)w"
  R"w(AXIS["ellipsoidal height (h)",up,ORDER[3],LENGTHUNIT["metre",1]],)w"
  R"w(USAGE[SCOPE["Geodesy. Navigation and positioning using GPS satellite system."],AREA["World."],)w"
  R"w(BBOX[-90,-180,90,180]],ID["EPSG",4979]])w";
constexpr std::string_view kWkt1_4326 =
  R"w(GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563,AUTHORITY["EPSG","7030"]],)w"
  R"w(AUTHORITY["EPSG","6326"]],PRIMEM["Greenwich",0,AUTHORITY["EPSG","8901"]],)w"
  R"w(UNIT["degree",0.0174532925199433,AUTHORITY["EPSG","9122"]],AXIS["Latitude",NORTH],)w"
  R"w(AXIS["Longitude",EAST],AUTHORITY["EPSG","4326"]])w";
constexpr std::string_view kWkt2_4326 =
  R"w(GEODCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,298.257223563,)w"
  R"w(LENGTHUNIT["metre",1]]],PRIMEM["Greenwich",0,ANGLEUNIT["degree",0.0174532925199433]],)w"
  R"w(CS[ellipsoidal,2],AXIS["geodetic latitude (Lat)",north,ORDER[1],ANGLEUNIT["degree",0.0174532925199433]],)w"
  R"w(AXIS["geodetic longitude (Lon)",east,ORDER[2],ANGLEUNIT["degree",0.0174532925199433]],ID["EPSG",4326]])w";

// Schema 1: the GeoPackage core (spec annex DDL, gpkg_crs_wkt form) and tnav's first tables.
constexpr std::string_view kSchema1 = R"sql(
CREATE TABLE gpkg_spatial_ref_sys (srs_name TEXT NOT NULL, srs_id INTEGER NOT NULL PRIMARY KEY,
  organization TEXT NOT NULL, organization_coordsys_id INTEGER NOT NULL,
  definition TEXT NOT NULL, description TEXT, definition_12_063 TEXT NOT NULL);
CREATE TABLE gpkg_contents (table_name TEXT NOT NULL PRIMARY KEY, data_type TEXT NOT NULL,
  identifier TEXT UNIQUE, description TEXT DEFAULT '',
  last_change DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  min_x DOUBLE, min_y DOUBLE, max_x DOUBLE, max_y DOUBLE, srs_id INTEGER,
  CONSTRAINT fk_gc_r_srs_id FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys(srs_id));
CREATE TABLE gpkg_geometry_columns (table_name TEXT NOT NULL, column_name TEXT NOT NULL,
  geometry_type_name TEXT NOT NULL, srs_id INTEGER NOT NULL, z TINYINT NOT NULL, m TINYINT NOT NULL,
  CONSTRAINT pk_geom_cols PRIMARY KEY (table_name, column_name),
  CONSTRAINT uk_gc_table_name UNIQUE (table_name),
  CONSTRAINT fk_gc_tn FOREIGN KEY (table_name) REFERENCES gpkg_contents(table_name),
  CONSTRAINT fk_gc_srs FOREIGN KEY (srs_id) REFERENCES gpkg_spatial_ref_sys (srs_id));
CREATE TABLE gpkg_extensions (table_name TEXT, column_name TEXT, extension_name TEXT NOT NULL,
  definition TEXT NOT NULL, scope TEXT NOT NULL,
  CONSTRAINT ge_tce UNIQUE (table_name, column_name, extension_name));
INSERT INTO gpkg_extensions VALUES ('gpkg_spatial_ref_sys', 'definition_12_063', 'gpkg_crs_wkt',
  'http://www.geopackage.org/spec130/#extension_crs_wkt', 'read-write');

CREATE TABLE app_meta (id INTEGER PRIMARY KEY, key TEXT NOT NULL UNIQUE, value TEXT NOT NULL);
CREATE TABLE sessions (id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,
  created DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  origin_lat DOUBLE NOT NULL, origin_lon DOUBLE NOT NULL, origin_h DOUBLE NOT NULL);
CREATE TABLE calibrations (id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id), method TEXT NOT NULL,
  created DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  heading_bias_deg DOUBLE NOT NULL, pitch_bias_deg DOUBLE NOT NULL, range_scale DOUBLE NOT NULL,
  offset_e_m DOUBLE NOT NULL, offset_n_m DOUBLE NOT NULL, offset_u_m DOUBLE NOT NULL,
  residual_rms_m DOUBLE, report_json TEXT NOT NULL, active BOOLEAN NOT NULL DEFAULT 0);
CREATE INDEX calibrations_session ON calibrations(session_id);
CREATE TABLE observations (id INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id),
  kind TEXT NOT NULL CHECK (kind IN ('target', 'reference')), name TEXT NOT NULL,
  time DOUBLE NOT NULL, lat DOUBLE NOT NULL, lon DOUBLE NOT NULL, h DOUBLE NOT NULL,
  heading DOUBLE NOT NULL, pitch DOUBLE NOT NULL, roll DOUBLE NOT NULL, range DOUBLE NOT NULL,
  source TEXT, line INTEGER);
CREATE INDEX observations_session ON observations(session_id);
CREATE TRIGGER observations_immutable BEFORE UPDATE ON observations
  BEGIN SELECT RAISE(ABORT, 'raw observations are immutable'); END;
CREATE TABLE targets (fid INTEGER PRIMARY KEY AUTOINCREMENT, geom POINT,
  session_id INTEGER NOT NULL REFERENCES sessions(id),
  observation_id INTEGER NOT NULL UNIQUE REFERENCES observations(id),
  name TEXT NOT NULL, session TEXT NOT NULL, time DATETIME,
  lat DOUBLE, lon DOUBLE, h DOUBLE, e DOUBLE, n DOUBLE, u DOUBLE,
  calibrated BOOLEAN NOT NULL DEFAULT 0, calibration_id INTEGER REFERENCES calibrations(id));
CREATE INDEX targets_session ON targets(session_id);
CREATE TABLE reference_points (fid INTEGER PRIMARY KEY AUTOINCREMENT, geom POINT,
  session_id INTEGER NOT NULL REFERENCES sessions(id), name TEXT NOT NULL, session TEXT NOT NULL,
  lat DOUBLE NOT NULL, lon DOUBLE NOT NULL, h DOUBLE NOT NULL, sigma_m DOUBLE NOT NULL,
  UNIQUE (session_id, name));
CREATE TABLE observer_positions (fid INTEGER PRIMARY KEY AUTOINCREMENT, geom POINT,
  session_id INTEGER NOT NULL REFERENCES sessions(id),
  observation_id INTEGER NOT NULL REFERENCES observations(id),
  session TEXT NOT NULL, sighted TEXT NOT NULL, time DATETIME,
  lat DOUBLE NOT NULL, lon DOUBLE NOT NULL, h DOUBLE NOT NULL, heading DOUBLE NOT NULL, pitch DOUBLE NOT NULL);
)sql";

// Schema 1, after the SRS rows the contents refer to.
constexpr std::string_view kSchema1Rows = R"sql(
INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) VALUES
  ('targets', 'features', 'targets', 'Targets positioned by tnav (derived from observations)', 4979),
  ('reference_points', 'features', 'reference_points', 'Known points used for calibration', 4979),
  ('observer_positions', 'features', 'observer_positions', 'Observer GNSS/INS positions, as measured', 4979),
  ('sessions', 'attributes', 'sessions', 'Survey sessions', NULL),
  ('observations', 'attributes', 'observations', 'Raw observations, as measured (immutable)', NULL),
  ('calibrations', 'attributes', 'calibrations', 'Calibrations of the observer set-up', NULL),
  ('app_meta', 'attributes', 'app_meta', 'tnav project metadata and schema version', NULL);
INSERT INTO gpkg_geometry_columns VALUES
  ('targets', 'geom', 'POINT', 4979, 1, 0),
  ('reference_points', 'geom', 'POINT', 4979, 1, 0),
  ('observer_positions', 'geom', 'POINT', 4979, 1, 0);
INSERT INTO app_meta (key, value) VALUES ('application', 'tnav');
)sql";

// Schema 2: the uncertainty figures of each target (metres).
constexpr std::string_view kSchema2 = R"sql(
ALTER TABLE targets ADD COLUMN ce90 DOUBLE;
ALTER TABLE targets ADD COLUMN le90 DOUBLE;
ALTER TABLE targets ADD COLUMN sep DOUBLE;
)sql";

void insert_srs_rows(Connection& db)
{
  Statement s = db.prepare("INSERT INTO gpkg_spatial_ref_sys (srs_name, srs_id, organization, "
                           "organization_coordsys_id, definition, description, definition_12_063) "
                           "VALUES (?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, "Undefined cartesian SRS").bind(2, -1).bind(3, "NONE").bind(4, -1).bind(5, "undefined")
    .bind(6, "undefined cartesian coordinate reference system").bind(7, "undefined").run();
  s.bind(1, "Undefined geographic SRS").bind(2, 0).bind(3, "NONE").bind(4, 0).bind(5, "undefined")
    .bind(6, "undefined geographic coordinate reference system").bind(7, "undefined").run();
  s.bind(1, "WGS 84 geodetic").bind(2, 4326).bind(3, "EPSG").bind(4, 4326).bind(5, kWkt1_4326)
    .bind(6, "longitude/latitude coordinates in decimal degrees on the WGS 84 spheroid").bind(7, kWkt2_4326).run();
  s.bind(1, "WGS 84 (3D)").bind(2, 4979).bind(3, "EPSG").bind(4, 4979).bind(5, "undefined")
    .bind(6, "WGS 84 geographic 3D: longitude, latitude (degrees), ellipsoidal height (metres)")
    .bind(7, kWkt2_4979).run();
}

void set_version(Connection& db, int version)
{
  db.prepare("INSERT INTO app_meta (key, value) VALUES ('schema_version', ?) "
             "ON CONFLICT (key) DO UPDATE SET value = excluded.value")
    .bind(1, std::to_string(version))
    .run();
  touch_contents(db, "app_meta");
}

std::optional<std::span<const std::uint8_t>> blob_arg(sqlite3_value* v)
{
  if (sqlite3_value_type(v) != SQLITE_BLOB)
  {
    return std::nullopt;
  }
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_value_blob(v));
  return std::span<const std::uint8_t>(data, static_cast<std::size_t>(sqlite3_value_bytes(v)));
}

enum class Bound
{
  min_x,
  max_x,
  min_y,
  max_y,
  min_z,
  max_z,
};

template <Bound B>
void st_bound(sqlite3_context* ctx, int, sqlite3_value** argv)
{
  const auto blob = blob_arg(argv[0]);
  const auto g = blob ? read_envelope(*blob) : std::nullopt;
  if (!g || g->empty)
  {
    sqlite3_result_null(ctx);
    return;
  }
  std::optional<double> value;
  switch (B)
  {
  case Bound::min_x: value = g->min_x; break;
  case Bound::max_x: value = g->max_x; break;
  case Bound::min_y: value = g->min_y; break;
  case Bound::max_y: value = g->max_y; break;
  case Bound::min_z: value = g->min_z; break;
  case Bound::max_z: value = g->max_z; break;
  }
  if (value)
  {
    sqlite3_result_double(ctx, *value);
  }
  else
  {
    sqlite3_result_null(ctx);
  }
}

void st_is_empty(sqlite3_context* ctx, int, sqlite3_value** argv)
{
  const auto blob = blob_arg(argv[0]);
  const auto g = blob ? read_envelope(*blob) : std::nullopt;
  if (!blob || blob->size() < 8 || (*blob)[0] != 'G' || (*blob)[1] != 'P')
  {
    sqlite3_result_null(ctx);
    return;
  }
  // A valid header whose body we cannot bound (a non-point without envelope) is not empty.
  sqlite3_result_int(ctx, g && g->empty ? 1 : 0);
}

void st_srid(sqlite3_context* ctx, int, sqlite3_value** argv)
{
  const auto blob = blob_arg(argv[0]);
  const auto g = blob ? read_envelope(*blob) : std::nullopt;
  if (!g)
  {
    sqlite3_result_null(ctx);
    return;
  }
  sqlite3_result_int(ctx, g->srs_id);
}

void st_geometry_type(sqlite3_context* ctx, int, sqlite3_value** argv)
{
  static constexpr std::string_view names[] = {"GEOMETRY", "POINT", "LINESTRING", "POLYGON", "MULTIPOINT",
    "MULTILINESTRING", "MULTIPOLYGON", "GEOMETRYCOLLECTION"};
  const auto blob = blob_arg(argv[0]);
  const auto g = blob ? read_envelope(*blob) : std::nullopt;
  if (!g || g->wkb_type >= std::size(names))
  {
    sqlite3_result_null(ctx);
    return;
  }
  const std::string_view name = names[g->wkb_type];
  sqlite3_result_text(ctx, name.data(), static_cast<int>(name.size()), SQLITE_STATIC);
}

// Schema 3: the sensor model of each session and of each calibration (kSensorColumns). Sessions
// made before it were computed under the paper's model, which is what they get.
void migrate_to_3(Connection& db)
{
  for (const std::string_view table : {"sessions", "calibrations"})
  {
    for (const std::string_view column : kSensorColumns)
    {
      db.exec(fmt::format("ALTER TABLE {} ADD COLUMN {} DOUBLE", table, column), "migrating to schema 3");
    }
  }
  std::string set;
  for (const std::string_view column : kSensorColumns)
  {
    set += fmt::format("{}{} = ?", set.empty() ? "" : ", ", column);
  }
  Statement update = db.prepare("UPDATE sessions SET " + set);
  const auto paper = sensor_values(SensorModel::paper());
  for (std::size_t i = 0; i < paper.size(); ++i)
  {
    update.bind(static_cast<int>(i) + 1, paper[i]);
  }
  update.run();
  touch_contents(db, "sessions");
  touch_contents(db, "calibrations");
}

// Schema 4: the 1-sigma a device stream reported for each shot (GST, PASHR), NULL where it said
// nothing; observations stored before it have none.
void migrate_to_4(Connection& db)
{
  for (const std::string_view column : kReportedSigmaColumns)
  {
    db.exec(fmt::format("ALTER TABLE observations ADD COLUMN {} DOUBLE", column), "migrating to schema 4");
  }
  touch_contents(db, "observations");
}

// Schema 5: the indexes that let a small import check its sightings against a large session at a
// cost independent of the session's size (import.cpp): the target and the reference sightings of
// each session by name. Partial, one per kind, so that a name is looked up among one kind alone.
// Two columns only: with the time as a third, an import of 2e5 rows took 25 % longer than without
// the indexes, with these 4 % (tnav_bench_import, docs/developer-guide.md "Performance").
void migrate_to_5(Connection& db)
{
  db.exec("CREATE INDEX observations_target_name ON observations(session_id, name) WHERE kind = 'target';"
          "CREATE INDEX observations_reference_name ON observations(session_id, name) WHERE kind = 'reference'",
    "migrating to schema 5");
  touch_contents(db, "observations");
}

// Schema 6: a target is named, a shot is one sighting of it. The per-shot layer `targets` becomes
// `shots` (with the station it was shot from, its residual in its target's estimate and its
// flag); the new `targets` holds one feature per named target (static: adjusted from all its
// shots; moving: its latest smoothed fix), `tracks` one LineString Z per moving target, and
// `stations` one point per observer set-up. Observations keep the motion the user gave. Every
// feature layer gets a GeoPackage R-tree index, and `layer_styles` QGIS's default styles.
// The derived rows are filled by the caller (Project::open recomputes every session).
constexpr std::string_view kSchema6 = R"sql(
ALTER TABLE observations ADD COLUMN motion TEXT;
ALTER TABLE targets RENAME TO shots;
INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id, min_x, min_y, max_x, max_y)
  SELECT 'shots', data_type, 'shots', 'Every target shot: its own position and figures (derived from observations)',
    srs_id, min_x, min_y, max_x, max_y FROM gpkg_contents WHERE table_name = 'targets';
UPDATE gpkg_geometry_columns SET table_name = 'shots' WHERE table_name = 'targets';
UPDATE gpkg_extensions SET table_name = 'shots' WHERE table_name = 'targets';
DELETE FROM gpkg_contents WHERE table_name = 'targets';
ALTER TABLE shots ADD COLUMN station INTEGER;
ALTER TABLE shots ADD COLUMN residual_m DOUBLE;
ALTER TABLE shots ADD COLUMN test DOUBLE;
ALTER TABLE shots ADD COLUMN flag TEXT;
DROP INDEX IF EXISTS targets_session;
CREATE INDEX shots_session_name ON shots(session_id, name, observation_id);
CREATE TABLE targets (fid INTEGER PRIMARY KEY AUTOINCREMENT, geom POINT,
  session_id INTEGER NOT NULL REFERENCES sessions(id), session TEXT NOT NULL, name TEXT NOT NULL,
  motion TEXT NOT NULL CHECK (motion IN ('static', 'moving')), motion_given BOOLEAN NOT NULL DEFAULT 0,
  shots INTEGER NOT NULL, used INTEGER NOT NULL, first_time DATETIME, last_time DATETIME,
  lat DOUBLE, lon DOUBLE, h DOUBLE, e DOUBLE, n DOUBLE, u DOUBLE, ce90 DOUBLE, le90 DOUBLE, sep DOUBLE,
  calibrated BOOLEAN NOT NULL DEFAULT 0, calibration_id INTEGER REFERENCES calibrations(id),
  chi_square DOUBLE, dof INTEGER, chi_square_limit DOUBLE,
  UNIQUE (session_id, name));
CREATE TABLE tracks (fid INTEGER PRIMARY KEY AUTOINCREMENT, geom LINESTRING,
  session_id INTEGER NOT NULL REFERENCES sessions(id), session TEXT NOT NULL, name TEXT NOT NULL,
  start_time DATETIME, end_time DATETIME, shots INTEGER NOT NULL, gated INTEGER NOT NULL,
  mean_speed DOUBLE, max_speed DOUBLE, last_speed DOUBLE, last_course DOUBLE,
  UNIQUE (session_id, name));
CREATE TABLE stations (fid INTEGER PRIMARY KEY AUTOINCREMENT, geom POINT,
  session_id INTEGER NOT NULL REFERENCES sessions(id), session TEXT NOT NULL, station INTEGER NOT NULL,
  first_time DATETIME, last_time DATETIME, first_seconds DOUBLE, last_seconds DOUBLE, seconds DOUBLE,
  observations INTEGER NOT NULL, lat DOUBLE NOT NULL, lon DOUBLE NOT NULL, h DOUBLE NOT NULL,
  UNIQUE (session_id, station));
INSERT INTO gpkg_contents (table_name, data_type, identifier, description, srs_id) VALUES
  ('targets', 'features', 'targets', 'One feature per named target: static ones adjusted from all their shots, moving ones at their latest smoothed fix', 4979),
  ('tracks', 'features', 'tracks', 'The smoothed track of each moving target', 4979),
  ('stations', 'features', 'stations', 'Observer set-ups: where the observer stood and for how long', 4979);
INSERT INTO gpkg_geometry_columns VALUES
  ('targets', 'geom', 'POINT', 4979, 1, 0),
  ('tracks', 'geom', 'LINESTRING', 4979, 1, 0),
  ('stations', 'geom', 'POINT', 4979, 1, 0);
)sql";

// An R-tree index that another writer (GDAL, QGIS) made on `table` before schema 6.
void drop_rtree(Connection& db, std::string_view table)
{
  std::vector<std::string> names;
  {
    Statement all = db.prepare("SELECT name FROM sqlite_master WHERE type = 'trigger' AND tbl_name = ?");
    all.bind(1, table);
    const std::string prefix = fmt::format("rtree_{}_geom_", table);
    while (all.step())
    {
      std::string name = all.column_text(0);
      if (name.rfind(prefix, 0) == 0)
      {
        names.push_back(std::move(name));
      }
    }
  }
  for (const std::string& name : names)
  {
    db.exec(fmt::format("DROP TRIGGER \"{}\"", name), "migrating to schema 6");
  }
  db.exec(fmt::format("DROP TABLE IF EXISTS \"rtree_{}_geom\"", table), "migrating to schema 6");
  db.prepare("DELETE FROM gpkg_extensions WHERE table_name = ? AND extension_name = 'gpkg_rtree_index'")
    .bind(1, table)
    .run();
}

// QGIS's default styles (its `layer_styles` table, read when a layer is opened): targets labelled
// by name and coloured by motion, shots as small points, tracks as lines, stations as triangles,
// reference points as stars, in the colours of tnav's snapshot.
std::string marker(std::string_view name, std::string_view shape, std::string_view colour, double size)
{
  return fmt::format(R"(<symbol type="marker" name="{}" alpha="1" clip_to_extent="1" force_rhr="0">)"
                     R"(<layer class="SimpleMarker" enabled="1" locked="0" pass="0"><Option type="Map">)"
                     R"(<Option name="name" type="QString" value="{}"/><Option name="color" type="QString" value="{},255"/>)"
                     R"(<Option name="outline_color" type="QString" value="35,35,35,255"/>)"
                     R"(<Option name="size" type="QString" value="{}"/></Option></layer></symbol>)",
    name, shape, colour, size);
}

std::string qml(std::string_view renderer, bool labels)
{
  std::string out = R"(<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>)"
                    R"(<qgis version="3.28.0" styleCategories="Symbology|Labeling">)";
  out += renderer;
  if (labels)
  {
    out += R"(<labeling type="simple"><settings calloutType="simple">)"
           R"(<text-style fieldName="name" isExpression="0" fontSize="9" textColor="20,20,20,255"/>)"
           R"(<placement placement="1" dist="1.5"/></settings></labeling>)";
  }
  out += "</qgis>";
  return out;
}

std::string single(std::string symbol)
{
  return R"(<renderer-v2 type="singleSymbol" symbollevels="0" enableorderby="0" forceraster="0"><symbols>)" + symbol +
         "</symbols></renderer-v2>";
}

void create_layer_styles(Connection& db)
{
  db.exec(R"sql(
CREATE TABLE IF NOT EXISTS layer_styles (id INTEGER PRIMARY KEY AUTOINCREMENT, f_table_catalog TEXT(256),
  f_table_schema TEXT(256), f_table_name TEXT(256), f_geometry_column TEXT(256), styleName TEXT(30),
  styleQML TEXT, styleSLD TEXT, useAsDefault BOOLEAN, description TEXT, owner TEXT(30), ui TEXT(30),
  update_time DATETIME DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')));
INSERT OR IGNORE INTO gpkg_contents (table_name, data_type, identifier, description)
  VALUES ('layer_styles', 'attributes', 'layer_styles', 'Default QGIS styles of the layers');
)sql",
    "creating the layer styles");
  const std::string targets =
    R"(<renderer-v2 type="categorizedSymbol" attr="motion" symbollevels="0" enableorderby="0" forceraster="0">)"
    R"(<categories><category render="true" symbol="0" value="static" label="static"/>)"
    R"(<category render="true" symbol="1" value="moving" label="moving"/></categories><symbols>)" +
    marker("0", "circle", "230,120,30", 3.2) + marker("1", "diamond", "220,40,40", 3.6) + "</symbols></renderer-v2>";
  const std::string tracks =
    R"(<renderer-v2 type="singleSymbol" symbollevels="0" enableorderby="0" forceraster="0"><symbols>)"
    R"(<symbol type="line" name="0" alpha="1" clip_to_extent="1" force_rhr="0"><layer class="SimpleLine" enabled="1" )"
    R"(locked="0" pass="0"><Option type="Map"><Option name="line_color" type="QString" value="220,40,40,255"/>)"
    R"(<Option name="line_width" type="QString" value="0.6"/></Option></layer></symbol></symbols></renderer-v2>)";
  const struct
  {
    std::string_view table;
    std::string style;
  } styles[] = {
    {"targets", qml(targets, true)},
    {"shots", qml(single(marker("0", "circle", "150,150,150", 1.4)), false)},
    {"tracks", qml(tracks, true)},
    {"stations", qml(single(marker("0", "triangle", "40,90,200", 3.6)), false)},
    {"reference_points", qml(single(marker("0", "star", "40,160,60", 4.0)), true)},
    {"observer_positions", qml(single(marker("0", "circle", "40,90,200", 1.2)), false)},
  };
  Statement insert = db.prepare("INSERT INTO layer_styles (f_table_catalog, f_table_schema, f_table_name, "
                                "f_geometry_column, styleName, styleQML, styleSLD, useAsDefault, description, owner) "
                                "VALUES ('', '', ?, 'geom', ?, ?, '', 1, 'tnav default style', 'tnav')");
  for (const auto& s : styles)
  {
    insert.bind(1, s.table).bind(2, s.table).bind(3, s.style).run();
  }
}

void migrate_to_6(Connection& db)
{
  for (const std::string_view table : {"targets", "reference_points", "observer_positions"})
  {
    drop_rtree(db, table);
  }
  db.exec(std::string(kSchema6), "migrating to schema 6");
  for (const std::string_view table : kFeatureTables)
  {
    create_rtree(db, table);
  }
  create_layer_styles(db);
  touch_contents(db, "observations");
}

// Schema 7: a shot or sighting can be deleted and restored while its observation stays as it was
// measured. `deletions` is an append-only log, one row per delete or restore of an observation
// (its UTC time, an optional note); the latest row of an observation (the largest id) decides
// whether it is deleted now. A plain attribute table, registered in gpkg_contents as the others.
// Also the station (observer set-up) a user gave with an observation (the `station` column), and
// each station's label; NULL where the station was found from the observer positions.
// Nothing is recomputed: a file of an older schema has no deletion and no station label.
constexpr std::string_view kSchema7 = R"sql(
CREATE TABLE deletions (id INTEGER PRIMARY KEY AUTOINCREMENT,
  observation_id INTEGER NOT NULL REFERENCES observations(id),
  session_id INTEGER NOT NULL REFERENCES sessions(id),
  action TEXT NOT NULL CHECK (action IN ('delete', 'restore')),
  time DATETIME NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')),
  note TEXT);
CREATE INDEX deletions_observation ON deletions(observation_id, id);
INSERT INTO gpkg_contents (table_name, data_type, identifier, description) VALUES
  ('deletions', 'attributes', 'deletions', 'Deletions and restores of observations (the latest of each decides)');
ALTER TABLE observations ADD COLUMN station TEXT;
ALTER TABLE stations ADD COLUMN label TEXT;
)sql";

void migrate_to_7(Connection& db)
{
  db.exec(std::string(kSchema7), "migrating to schema 7");
  touch_contents(db, "deletions");
  touch_contents(db, "observations");
  touch_contents(db, "stations");
}

} // namespace

namespace
{

constexpr std::string_view kRtreeRow =
  "VALUES (NEW.fid, ST_MinX(NEW.geom), ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom))";
constexpr std::string_view kRtreePresent = "NEW.geom NOT NULL AND NOT ST_IsEmpty(NEW.geom)";

// The R-tree's insert trigger (create_rtree, resume_rtree_inserts).
std::string rtree_insert_trigger(std::string_view table)
{
  return fmt::format(R"sql(CREATE TRIGGER "rtree_{0}_geom_insert" AFTER INSERT ON "{0}" WHEN ({2})
  BEGIN INSERT OR REPLACE INTO "rtree_{0}_geom" {1}; END;)sql",
    table, kRtreeRow, kRtreePresent);
}

// Index the rows of `table` from fid `after` on (all: 0).
void fill_rtree(Connection& db, std::string_view table, std::int64_t after)
{
  db.prepare(fmt::format("INSERT OR REPLACE INTO \"rtree_{0}_geom\" SELECT fid, ST_MinX(geom), ST_MaxX(geom), "
                         "ST_MinY(geom), ST_MaxY(geom) FROM \"{0}\" WHERE fid > ? AND geom NOT NULL AND NOT "
                         "ST_IsEmpty(geom)",
               table))
    .bind(1, after)
    .run();
}

} // namespace

std::vector<DeferredRtree> defer_rtree_inserts(Connection& db, std::span<const std::string_view> tables)
{
  std::vector<DeferredRtree> out;
  for (const std::string_view table : tables)
  {
    const std::string trigger = fmt::format("rtree_{}_geom_insert", table);
    Statement has = db.prepare("SELECT count(*) FROM sqlite_master WHERE type = 'trigger' AND name = ? AND tbl_name = ?");
    has.bind(1, trigger).bind(2, table);
    if (!has.step() || has.column_int(0) == 0)
    {
      continue;
    }
    const std::int64_t after =
      db.query_int(fmt::format("SELECT coalesce(max(fid), 0) FROM \"{}\"", table)).value_or(0);
    db.exec(fmt::format("DROP TRIGGER \"{}\"", trigger), "deferring an R-tree's inserts");
    out.push_back({std::string(table), after, {}, false});
  }
  return out;
}

void resume_rtree_inserts(Connection& db, std::span<const DeferredRtree> deferred)
{
  for (const DeferredRtree& d : deferred)
  {
    // Packing the whole tree costs about a microsecond an entry, inserting into it ten or more:
    // a tree is packed anew when the rows written since are more than a tenth of what it holds.
    const std::int64_t held =
      db.query_int(fmt::format("SELECT count(*) FROM \"rtree_{}_geom_rowid\"", d.table)).value_or(0);
    // The rows written since: `added`, when the table's last fid is the last of them (a row
    // added after them would have a larger one), else counted.
    bool all_added = false;
    if (d.known)
    {
      const std::int64_t last =
        db.query_int(fmt::format("SELECT coalesce(max(fid), 0) FROM \"{}\"", d.table)).value_or(0);
      all_added = d.added.empty() ? last <= d.after : last == d.added.back().fid;
    }
    const std::int64_t written =
      all_added ? static_cast<std::int64_t>(d.added.size())
                : db.query_int(fmt::format("SELECT count(*) FROM \"{}\" WHERE fid > {}", d.table, d.after)).value_or(0);
    if (written * 10 > held)
    {
      if (all_added)
      {
        pack_rtree(db, d.table, d.after, d.added);
      }
      else
      {
        pack_rtree(db, d.table);
      }
    }
    else
    {
      fill_rtree(db, d.table, d.after);
    }
    db.exec(rtree_insert_trigger(d.table), "restoring an R-tree's insert trigger");
  }
}

void create_rtree(Connection& db, std::string_view table)
{
  // The GeoPackage R-tree spatial index extension (GeoPackage 1.3, annex F.3): the virtual table
  // and the triggers that keep it, named as the standard names them, so GDAL and QGIS use it.
  const std::string rtree = fmt::format("rtree_{}_geom", table);
  const std::string_view row = kRtreeRow;
  const std::string_view present = kRtreePresent;
  const std::string absent = "NEW.geom ISNULL OR ST_IsEmpty(NEW.geom)";
  db.exec(fmt::format(R"sql(CREATE VIRTUAL TABLE "{}" USING rtree(id, minx, maxx, miny, maxy))sql", rtree),
    fmt::format("creating the R-tree index of {}", table));
  pack_rtree(db, table);
  db.exec(rtree_insert_trigger(table), fmt::format("creating the R-tree index of {}", table));
  db.exec(fmt::format(R"sql(
CREATE TRIGGER "{0}_update1" AFTER UPDATE OF geom ON "{1}" WHEN OLD.fid = NEW.fid AND ({3})
  BEGIN INSERT OR REPLACE INTO "{0}" {2}; END;
CREATE TRIGGER "{0}_update2" AFTER UPDATE OF geom ON "{1}" WHEN OLD.fid = NEW.fid AND ({4})
  BEGIN DELETE FROM "{0}" WHERE id = OLD.fid; END;
CREATE TRIGGER "{0}_update3" AFTER UPDATE ON "{1}" WHEN OLD.fid != NEW.fid AND ({3})
  BEGIN DELETE FROM "{0}" WHERE id = OLD.fid; INSERT OR REPLACE INTO "{0}" {2}; END;
CREATE TRIGGER "{0}_update4" AFTER UPDATE ON "{1}" WHEN OLD.fid != NEW.fid AND ({4})
  BEGIN DELETE FROM "{0}" WHERE id IN (OLD.fid, NEW.fid); END;
CREATE TRIGGER "{0}_delete" AFTER DELETE ON "{1}" WHEN OLD.geom NOT NULL
  BEGIN DELETE FROM "{0}" WHERE id = OLD.fid; END;
)sql",
            rtree, table, row, present, absent),
    fmt::format("creating the R-tree index of {}", table));
  db.prepare("INSERT INTO gpkg_extensions (table_name, column_name, extension_name, definition, scope) "
             "VALUES (?, 'geom', 'gpkg_rtree_index', 'http://www.geopackage.org/spec120/#extension_rtree', 'write-only')")
    .bind(1, table)
    .run();
}

std::array<double, 14> sensor_values(const SensorModel& m)
{
  return {m.east.bias, m.east.sigma, m.north.bias, m.north.sigma, m.up.bias, m.up.sigma, m.heading.bias,
    m.heading.sigma, m.pitch.bias, m.pitch.sigma, m.range.constant.bias, m.range.constant.sigma,
    m.range.proportional.bias, m.range.proportional.sigma};
}

SensorModel sensor_model_of(const std::array<double, 14>& v)
{
  SensorModel m;
  m.east = {v[0], v[1]};
  m.north = {v[2], v[3]};
  m.up = {v[4], v[5]};
  m.heading = {v[6], v[7]};
  m.pitch = {v[8], v[9]};
  m.range.constant = {v[10], v[11]};
  m.range.proportional = {v[12], v[13]};
  return m;
}

std::string sensor_column_list(std::string_view prefix)
{
  std::string out;
  for (const std::string_view column : kSensorColumns)
  {
    out += fmt::format("{}{}{}", out.empty() ? "" : ", ", prefix, column);
  }
  return out;
}

void migrate(Connection& db, int from)
{
  static_assert(kSchemaVersion == 7, "a new schema version needs its step here");
  if (from < 1)
  {
    db.exec(std::string(kSchema1), "creating the GeoPackage tables (schema 1)");
    insert_srs_rows(db);
    db.exec(std::string(kSchema1Rows), "registering the layers (schema 1)");
  }
  if (from < 2)
  {
    db.exec(std::string(kSchema2), "migrating to schema 2");
    touch_contents(db, "targets");
  }
  if (from < 3)
  {
    migrate_to_3(db);
  }
  if (from < 4)
  {
    migrate_to_4(db);
  }
  if (from < 5)
  {
    migrate_to_5(db);
  }
  if (from < 6)
  {
    migrate_to_6(db);
  }
  if (from < 7)
  {
    migrate_to_7(db);
  }
  set_version(db, kSchemaVersion);
}

void register_sql_functions(Connection& db)
{
  struct Function
  {
    const char* name;
    void (*f)(sqlite3_context*, int, sqlite3_value**);
  };
  static constexpr Function functions[] = {
    {"ST_MinX", st_bound<Bound::min_x>},
    {"ST_MaxX", st_bound<Bound::max_x>},
    {"ST_MinY", st_bound<Bound::min_y>},
    {"ST_MaxY", st_bound<Bound::max_y>},
    {"ST_MinZ", st_bound<Bound::min_z>},
    {"ST_MaxZ", st_bound<Bound::max_z>},
    {"ST_IsEmpty", st_is_empty},
    {"ST_SRID", st_srid},
    {"ST_GeometryType", st_geometry_type},
  };
  for (const Function& fn : functions)
  {
    const int rc = sqlite3_create_function_v2(db.handle(), fn.name, 1,
      SQLITE_UTF8 | SQLITE_DETERMINISTIC | SQLITE_INNOCUOUS, nullptr, fn.f, nullptr, nullptr, nullptr);
    if (rc != SQLITE_OK)
    {
      fail(db.handle(), rc, db.file(), fmt::format("registering the SQL function {}", fn.name));
    }
  }
}

void Bounds::add(double x, double y)
{
  if (!(std::isfinite(x) && std::isfinite(y)))
  {
    return; // ST_MinX and friends skip such points too (NULL geometries aside, tnav writes none)
  }
  if (empty)
  {
    min_x = max_x = x;
    min_y = max_y = y;
    empty = false;
    return;
  }
  min_x = std::min(min_x, x);
  max_x = std::max(max_x, x);
  min_y = std::min(min_y, y);
  max_y = std::max(max_y, y);
}

void touch_contents_added(Connection& db, std::string_view table, const Bounds& added)
{
  if (added.empty)
  {
    db.prepare("UPDATE gpkg_contents SET last_change = strftime('%Y-%m-%dT%H:%M:%fZ','now') WHERE table_name = ?")
      .bind(1, table)
      .run();
    return;
  }
  // An empty layer has NULL bounds: coalesce takes the new rows' then.
  db.prepare("UPDATE gpkg_contents SET last_change = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
             "min_x = min(coalesce(min_x, ?1), ?1), max_x = max(coalesce(max_x, ?2), ?2), "
             "min_y = min(coalesce(min_y, ?3), ?3), max_y = max(coalesce(max_y, ?4), ?4) WHERE table_name = ?5")
    .bind(1, added.min_x)
    .bind(2, added.max_x)
    .bind(3, added.min_y)
    .bind(4, added.max_y)
    .bind(5, table)
    .run();
}

void touch_contents(Connection& db, std::string_view table)
{
  bool feature = false;
  for (const std::string_view t : kFeatureTables)
  {
    feature = feature || t == table;
  }
  if (feature)
  {
    db.prepare(fmt::format("UPDATE gpkg_contents SET last_change = strftime('%Y-%m-%dT%H:%M:%fZ','now'), "
                           "(min_x, max_x, min_y, max_y) = (SELECT min(ST_MinX(geom)), max(ST_MaxX(geom)), "
                           "min(ST_MinY(geom)), max(ST_MaxY(geom)) FROM \"{}\") WHERE table_name = ?",
                 table))
      .bind(1, table)
      .run();
  }
  else
  {
    db.prepare("UPDATE gpkg_contents SET last_change = strftime('%Y-%m-%dT%H:%M:%fZ','now') WHERE table_name = ?")
      .bind(1, table)
      .run();
  }
}

} // namespace tnav::storage::detail
