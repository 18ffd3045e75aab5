#pragma once
/// @file
/// Exports of target features: a CSV point table, RFC 7946 GeoJSON, KML and Cursor-on-Target;
/// and the tracks of moving targets (the app computes them with core's track filter and hands them
/// in as TrackRow values).

#include <tnav/storage/project.hpp>

#include <filesystem>
#include <iosfwd>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tnav
{
class Crs;
class Geoid;
} // namespace tnav

namespace tnav::storage
{

/// What an export gives beside the WGS84 positions: the CSV's `x,y,z` columns in a coordinate
/// reference system (none without one), the geoid of KML's altitudes (EGM96 when null).
struct ExportPositions
{
  const Crs* crs = nullptr;
  const Geoid* geoid = nullptr;
  /// Without `crs`: the CRS of each session (by name) for the CSV's `x,y,z`, e.g. the UTM zone of
  /// its origin (ops with_session_crs).
  std::map<std::string, const Crs*, std::less<>> session_crs;
  /// The CRS of the targets of `session` (`crs`, else its entry of `session_crs`), none without.
  [[nodiscard]] const Crs* crs_of(std::string_view session) const;
};

enum class ExportFormat
{
  csv,
  geojson,
  kml,
  cot,
};

/// One epoch of a moving target's track: the estimate at one shot.
struct TrackEpochRow
{
  double time = 0;  ///< seconds since 1970-01-01T00:00:00Z (or the file's epoch), as the shot's
  Geodetic position; ///< WGS84, ellipsoidal height
  double speed = std::numeric_limits<double>::quiet_NaN();        ///< horizontal (m/s); NaN: unknown
  double speed_sigma = std::numeric_limits<double>::quiet_NaN();  ///< 1-sigma (m/s)
  double course = std::numeric_limits<double>::quiet_NaN();       ///< clockwise from north (degrees)
  double course_sigma = std::numeric_limits<double>::quiet_NaN(); ///< 1-sigma (degrees)
  bool gated = false; ///< the shot failed the filter's gate (the estimate did not use it)
};

/// The track of one named target in one session: its shots over time, in time order.
struct TrackRow
{
  std::string name;
  std::string session;
  bool calibrated = false;
  std::vector<TrackEpochRow> epochs;
};

/// How a CSV export writes its text cells (names, sessions). `neutralised` (the default): a cell
/// that starts with `=`, `+`, `-`, `@`, a tab or a carriage return gets a leading `'`, so that a
/// spreadsheet shows it as text instead of evaluating it as a formula (`=HYPERLINK(...)`). `raw`:
/// as stored (`tnav export --raw-csv`).
enum class CsvCells
{
  neutralised,
  raw,
};

/// `csv`, `geojson`, `kml` or `cot`; nullopt otherwise.
[[nodiscard]] std::optional<ExportFormat> export_format(std::string_view name);

/// CSV with a header row `name,session,time,lat,lon,h,e,n,u,ce90,le90,sep,calibrated,calibration_id`
/// (RFC 4180 quoting; empty fields for unknown values; numbers round-trip).
void write_csv(std::ostream& out, std::span<const TargetRow> targets, CsvCells cells = CsvCells::neutralised);
/// RFC 7946 GeoJSON FeatureCollection: Point geometries `[lon, lat, h]` (WGS84, longitude in
/// [-180, 180]), the target attributes as properties, no `crs` member; beside `h` the height above
/// the geoid `H`, `geoid_separation` N (H = h - N) and the `geoid`'s name.
void write_geojson(std::ostream& out, std::span<const TargetRow> targets);
/// KML 2.2: one Placemark per target in one Folder per session. KML altitudes are above the geoid
/// (mean sea level), so points are `absolute` at the height above the geoid H = h - N (EGM96, or
/// ExportPositions::geoid), which the ExtendedData has beside the ellipsoidal height (`h`, `H`).
void write_kml(std::ostream& out, std::span<const TargetRow> targets);
/// Cursor-on-Target 2.0, as TAK clients take it: one `<event>` document per named target.
/// - `uid`: `cot_uid(project, name)`, the same for the target in every export, session and
///   `cot-send`, so that a client moves its marker instead of adding one.
/// - `type` `a-u-G` (unknown ground), `how` `m-l` (machine, laser range finder: the point is
///   computed from a GNSS/INS fix and a laser range, not placed or estimated by a person).
/// - `point`: `hae` the ellipsoidal height; `ce`/`le` the CE90/LE90 (90 % horizontal radius,
///   90 % vertical half-interval, metres), as TAK clients read them, and said so in `remarks`;
///   9999999 (CoT's "unknown") when the uncertainty is not known. Numbers in plain decimal
///   notation (xs:decimal has no exponent).
/// - `time` and `start` the fix's time, `stale` a day later.
/// - `detail`: `contact@callsign` the name, `precisionlocation` CALC, `remarks`, and for a moving
///   target `track@course` (degrees from north) and `@speed` (m/s) of its latest track epoch.
struct CotEvent
{
  std::string uid;
  std::string name;
  std::string xml; ///< the whole document: `<?xml ...?>`, a newline, the `<event>`, a newline
};

/// The uid of a named target: the RFC 4122 name-based UUID (version 5, SHA-1) in the URL
/// namespace of the name `tnav:PROJECT/NAME`; PROJECT is the project's key (`cot_project_key`).
[[nodiscard]] std::string cot_uid(std::string_view project, std::string_view name);
/// The key a project's uids are made from: its title (`tnav new --name`), or, when it has none,
/// the file's name without folder and extension.
[[nodiscard]] std::string cot_project_key(std::string_view title, const std::filesystem::path& file);
/// One event per named target of `targets` (the named-target rows of any sessions): a name in
/// several sessions is one uid, so its latest fix is the event. `tracks` give moving targets their
/// course and speed.
/// `detail` also has `<tnav geoid="EGM96 (egm96_15.gtx)" geoid_separation="N" height_above_geoid="H"/>`
/// (H = hae - N, of `geoid`, EGM96 when null), which `remarks` repeats; `hae` stays ellipsoidal.
[[nodiscard]] std::vector<CotEvent> cot_events(std::span<const TargetRow> targets, std::span<const TrackRow> tracks,
  std::string_view project, const Geoid* geoid = nullptr);
/// A TAK data package at `file` (a zip): `MANIFEST/manifest.xml` (MissionPackageManifest version
/// 2, Configuration uid and name, one Content per event carrying its uid) and `UID/UID.cot` per
/// event. The package's uid is `cot_uid(project, "")`. Throws tnav::Error naming the file.
void write_cot_package(const std::filesystem::path& file, std::span<const CotEvent> events, std::string_view project);
/// The manifest of that package.
[[nodiscard]] std::string cot_manifest(std::span<const CotEvent> events, std::string_view project);

void write(std::ostream& out, ExportFormat format, std::span<const TargetRow> targets,
  CsvCells cells = CsvCells::neutralised);

/// With tracks (each of two or more epochs):
/// - CSV: the same rows, with the columns `track,track_lat,track_lon,track_h,speed,speed_sigma,
///   course,course_sigma,gated` added: on a target row that is a shot of a track (same session,
///   name and observation time), the track's name and its estimate at that epoch; empty otherwise.
///   So a track is its rows with that `track` value, one row per epoch.
/// - GeoJSON: after the Points, one Feature per track with a LineString `[[lon, lat, h], ...]`
///   (RFC 7946 section 3.1.4) and properties `kind` ("track"), `name`, `session`, `calibrated`,
///   `start`, `end` and per-vertex arrays `times` (ISO 8601), `speed`, `speed_sigma`, `course`,
///   `course_sigma`, `gated` (null for unknown values); its `id` is the string
///   "track:SESSION:NAME". A track that crosses the antimeridian is not split.
/// - KML: in each session's Folder, a Folder "tracks" with one Placemark per track holding a
///   `gx:Track` (`when`, `gx:coord` lon lat H, `absolute` as the points; the ellipsoidal
///   height, speed and course per epoch in `gx:SimpleArrayData` of the Schema `tnav_track`).
/// With a CRS in `positions`, the CSV has the columns `x,y,z,crs` last: each target in the CRS of
/// its session, in its axis order and units, and that CRS's code (GeoJSON stays WGS84, RFC 7946).
/// GeoJSON's properties and a Cursor-on-Target event's detail have the height above the geoid
/// (`positions.geoid`, EGM96 when null) beside the ellipsoidal height.
void write(std::ostream& out, ExportFormat format, std::span<const TargetRow> targets,
  std::span<const TrackRow> tracks, CsvCells cells = CsvCells::neutralised, const ExportPositions& positions = {});
void write_csv(std::ostream& out, std::span<const TargetRow> targets, std::span<const TrackRow> tracks,
  CsvCells cells = CsvCells::neutralised, const ExportPositions& positions = {});
void write_geojson(std::ostream& out, std::span<const TargetRow> targets, std::span<const TrackRow> tracks,
  const ExportPositions& positions = {});
void write_kml(std::ostream& out, std::span<const TargetRow> targets, std::span<const TrackRow> tracks,
  const ExportPositions& positions = {});

} // namespace tnav::storage
