#pragma once
/// @file
/// The tnav project file: one SQLite file that is a valid OGC GeoPackage 1.3 holding survey
/// sessions, their raw observations and reference points, their calibrations, and the targets
/// computed from them.
///
/// Layout (see storage/README.md): PointZ feature layers in EPSG:4979 `targets`,
/// `reference_points` and `observer_positions`; attribute tables `sessions`, `observations`,
/// `calibrations`, `deletions` (schema 7) and `app_meta` (tnav's schema version). Raw observations
/// are immutable (a trigger refuses UPDATE; a deletion is an entry of `deletions`); targets are
/// derived and recomputed when a calibration is stored or removed.
///
/// Every connection runs with foreign keys on, `journal_mode=DELETE`, `synchronous=FULL` and a
/// busy timeout, and registers the SQL functions GDAL's R-tree triggers call (`ST_IsEmpty`,
/// `ST_MinX`, `ST_MaxX`, `ST_MinY`, `ST_MaxY`, plus `ST_MinZ`, `ST_MaxZ`, `ST_SRID`,
/// `ST_GeometryType`). Writes are one transaction each: on any error nothing is written.
///
/// Thread safety: a Project is used by one thread at a time. Several processes may open one file;
/// SQLite's locks serialise writers and readers wait (busy timeout) instead of failing.

#include <tnav/core/calibration.hpp>
#include <tnav/core/named_target.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/shot_sigma.hpp>
#include <tnav/core/sighting.hpp>
// format_time_iso8601, which project.cpp takes from here.
#include <tnav/core/time.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace tnav::storage
{

/// tnav's project schema version, kept in `app_meta` (the GeoPackage `user_version` is taken).
/// 1: the first schema. 2: uncertainty columns on targets (ce90, le90, sep). 3: the sensor model
/// of each session and of each calibration (`sensor_*` columns; sessions of older files get the
/// paper's model, under which their figures were computed). 4: the 1-sigma a device stream
/// reported for each shot (`reported_sigma_*` columns on observations, NULL where none).
/// 5: indexes of each session's target and reference sightings by name, so that a shot
/// stored by the survey shell is checked at a cost independent of the session's size.
/// 6: named targets (the `targets` layer: one feature per named target, static ones adjusted from
/// all their shots, moving ones at their latest smoothed fix), `shots` (what `targets` was, with
/// the station, residual and flag of each shot), `tracks`, `stations`, the motion given with each
/// observation, R-tree indexes on every feature layer and QGIS's default styles.
/// 7: `deletions`, the append-only log of the shots and sightings deleted and restored (the
/// observations stay as they were measured; the latest entry of an observation decides), and the
/// station labels a user gave (`observations.station`, `stations.label`).
inline constexpr int kSchemaVersion = 7;

/// A failure of the project file: it cannot be opened, is not a tnav project, is from a newer
/// tnav, is read-only, the disk is full, SQLite reported an error. The message names the file.
class StorageError : public Error
{
public:
  using Error::Error;
};

/// One survey session.
struct SessionInfo
{
  std::int64_t id = 0;
  std::string name;
  std::string created;           ///< ISO 8601 UTC
  Geodetic origin;               ///< the session frame: ENU at the first observer position
  std::int64_t observations = 0; ///< raw observations (targets and references)
  std::int64_t targets = 0;      ///< target features
  std::int64_t references = 0;   ///< reference points
  std::optional<std::string> calibration; ///< method of the active calibration, if any
  /// The sensor model the session was imported with (the paper's for sessions made before schema 3).
  SensorModel sensor_model = SensorModel::paper();
  /// The model after the active calibration (`calibrated_model`), under which the session's targets'
  /// figures are computed; none without a calibration or for one stored before schema 3.
  std::optional<SensorModel> calibrated_model;
};

/// One target feature.
struct TargetRow
{
  std::int64_t fid = 0;
  std::int64_t observation_id = 0;
  std::string name;
  std::string session;
  double time = 0;                 ///< seconds since 1970-01-01T00:00:00Z (or the file's epoch)
  Geodetic position;               ///< WGS84
  Vector3 enu = Vector3::Zero();   ///< in the session frame (metres)
  std::optional<double> ce90;      ///< horizontal 90 % radius (metres), when the uncertainty is known
  std::optional<double> le90;      ///< vertical 90 % half-interval (metres)
  std::optional<double> sep;       ///< spherical error probable: the 50 % radius (metres)
  bool calibrated = false;
  std::optional<std::int64_t> calibration_id;
  std::int64_t session_id = 0;     ///< the session (observer set-up) the target was shot in
  Observation observation;         ///< the raw observation the target comes from
  ShotSigma reported;              ///< the 1-sigmas the device stream reported for the shot (NaN: none)
  /// The corrected observation and the model the target's figures are under (core shot.hpp
  /// `derive_shot`): what every front-end measures, draws and exports it with.
  DerivedShot shot;
  /// The observer set-up (station) of the session the shot was taken from (1, 2, ...; 0 before
  /// schema 6), and the key of the set-up among all sessions' (`setup_key`): shots of one set-up
  /// share its systematic errors (core shot.hpp `shot_terms`).
  std::int64_t station = 0;
  std::int64_t setup = 0;
  /// The motion given with the shot (none: decided from the target's shots).
  std::optional<Motion> motion;
  Geodetic session_origin; ///< the session frame's origin (`enu` is in it)
  /// A row that stands for a named target (ops LatestTargets): the errors of its estimate, which
  /// a measure from or to it takes (core shot.hpp `difference_covariance`). None: the shot's own
  /// (`row_errors`).
  std::optional<EstimateErrors> errors;
  /// The shot is deleted (schema 7: the latest entry of its observation in `deletions`): it is
  /// left out of its named target (`name_targets`), and `Project::targets` hands it out only when
  /// asked to.
  bool deleted = false;
};

/// The errors a measure takes for `row`: its estimate's when it stands for a named target, else
/// its shot's (core `shot_errors`).
[[nodiscard]] EstimateErrors row_errors(const TargetRow& row);

/// A session's observer set-ups (stations) are found from the observer positions in the order the
/// sightings came: a sighting begins a new station when the observer is more than kStationRadius
/// metres from where the current one began, or more than kStationGap seconds passed since its
/// last sighting.
inline constexpr double kStationRadius = 5.0;
inline constexpr double kStationGap = 600.0;

/// The key of a station of a session among all sessions' stations.
[[nodiscard]] constexpr std::int64_t setup_key(std::int64_t session_id, std::int64_t station)
{
  return session_id * 1'000'000 + station;
}

/// A named target of a session from all its shots (core named_target.hpp `estimate_target`),
/// as the project file's `targets` layer holds it and every front-end shows it.
struct NamedTarget
{
  std::int64_t session_id = 0;
  std::string session;
  std::string name;
  TargetEstimate estimate;
  Vector3 enu = Vector3::Zero(); ///< of the estimate, in the session frame
  bool calibrated = false;
  std::optional<std::int64_t> calibration_id;
  bool has_figures = true;       ///< the shots' uncertainty is known (an import without it leaves none)
  std::vector<std::size_t> rows; ///< its shots: indices into the rows it was made from, in their order
};

/// The named targets of `rows` (shots of any sessions), in the order of their first shot: a name
/// shot once is that shot, its numbers taken from the row as stored; a name shot more often goes
/// through `estimate_target`. A deleted row is left out (a name whose shots are all deleted has no
/// target). The one function that makes the `targets` layer and every front-end's named targets.
[[nodiscard]] std::vector<NamedTarget> name_targets(std::span<const TargetRow> rows);

/// A sighting of a session (a target shot or a reference sighting) and whether it is deleted now,
/// for `Project::set_deleted`.
struct SightingState
{
  std::int64_t observation_id = 0;
  std::int64_t session_id = 0;
  std::string session;
  std::string name; ///< a target shot's current name (a rename follows it), a reference sighting's name
  SightingKind kind = SightingKind::target;
  double time = 0;
  bool deleted = false;
};

/// One entry of the `deletions` log (schema 7): an observation deleted or restored.
struct DeletionEntry
{
  std::int64_t id = 0;
  std::int64_t observation_id = 0;
  std::string session;
  bool deleted = true;  ///< a deletion (false: a restore)
  std::string time;     ///< ISO 8601 UTC
  std::string note;
};

/// A reference point of a session.
struct StoredReference
{
  std::string session;
  ReferencePoint point;
};

/// A calibration stored for a session.
struct StoredCalibration
{
  std::int64_t id = 0;
  std::string session;
  std::string method;       ///< e.g. "paper", "exact", "full"
  std::string created;      ///< ISO 8601 UTC
  Calibration calibration;
  double residual_rms_m = 0;
  std::string report_json;  ///< the estimator's report, as given
  bool active = false;
};

/// Everything of a session that is not derived, as `Project::record` reads it and
/// `Project::write_record` writes it into another project (merge.hpp, `tnav merge`, `push`, `pull`):
/// the derived layers (shots, targets, tracks, stations, observer positions) are recomputed from it.
struct SessionRecord
{
  /// One observation, in the session's order.
  struct Entry
  {
    Sighting sighting;
    ShotSigma reported;     ///< the 1-sigmas the device stream reported (NaN: none)
    std::string source;     ///< the file or stream it was imported from
    /// A target shot's name now (a rename changes it; the observation keeps the one it was shot under).
    std::string shot_name;
  };
  /// One calibration, active or not, as it was stored.
  struct StoredCal
  {
    std::string method;
    std::string created; ///< ISO 8601 UTC, as stored
    Calibration calibration;
    std::optional<double> residual_rms_m;
    std::string report_json;
    bool active = false;
    std::optional<SensorModel> calibrated_model;
  };
  /// One entry of the deletions log.
  struct Deletion
  {
    std::size_t entry = 0; ///< index into `entries`
    bool deleted = true;   ///< a deletion (false: a restore)
    std::string time;      ///< ISO 8601 UTC, as stored
    std::optional<std::string> note;
  };
  std::string name;
  std::string created;
  Geodetic origin;
  SensorModel sensor_model = SensorModel::paper();
  std::vector<Entry> entries;
  std::vector<ReferencePoint> references;
  std::vector<StoredCal> calibrations;
  std::vector<Deletion> deletions;
};

struct ImportOptions
{
  /// Session to import into; created if it does not exist. Required (the CLI defaults it to the
  /// observation file's stem).
  std::string session;
  /// Accept observations identical to ones already in the session or in the same input.
  bool allow_duplicates = false;
  /// Name of the observation source, kept with each observation and used in messages.
  std::string source;
  /// Name of the reference point source, used in messages.
  std::string references_source;
  /// The sensor model of a new session (none: the paper's). For an existing session it must equal
  /// the session's stored model (none: the stored one is used).
  std::optional<SensorModel> sensor_model;
  /// Compute each target's CE90, LE90 and SEP under the session's sensor model. Without, those
  /// columns stay NULL until the session's targets are recomputed (store or remove a calibration,
  /// `recompute_targets`); the uncertainty is most of an import's time.
  bool uncertainty = true;
  /// The 1-sigma the device stream reported for each sighting (GST position, PASHR attitude; NaN
  /// where it said nothing), in the order of the sightings, or empty. Kept with each observation
  /// (schema 4), they replace the random parts of the session's model for that shot's figures
  /// (`sensor_model_for`), at import and at every recompute.
  std::span<const ShotSigma> reported;
};

struct ImportResult
{
  std::int64_t session_id = 0;
  bool created_session = false;
  std::int64_t observations = 0;
  std::int64_t targets = 0;
  std::int64_t references = 0;
};

/// The coordinate reference system a project shows and exports its positions in (`tnav new
/// --crs`, `tnav crs`), as recorded: its definition in `app_meta` (keys `crs`, `crs_srs_id`) and
/// its own row of `gpkg_spatial_ref_sys`, so that a GIS finds it. The layers stay EPSG:4979.
struct ProjectCrs
{
  std::string code; ///< the definition as given ("EPSG:32652+5773")
  std::string name; ///< PROJ's name of it
  std::string wkt1; ///< GDAL's WKT1 (the `definition` column; "undefined" when empty)
  std::string wkt2; ///< WKT2 (the `definition_12_063` column)
  std::optional<std::pair<std::string, int>> identifier; ///< its own code ("EPSG", 32652), when it has one
  std::int64_t srs_id = 0; ///< its gpkg_spatial_ref_sys row (set when read back)
};

/// The rasters a project shows under its scenes (`snapshot`, `view`, `survey`, `report`), kept in
/// `app_meta` (keys `terrain`, `imagery`, `terrain_heights`) as given: the app stores the paths
/// relative to the project file's folder. Empty: none.
struct ProjectGround
{
  std::string terrain;         ///< a height model
  std::string imagery;         ///< an image draped over the ground
  std::string terrain_heights; ///< what the height model's heights are above ("geoid", "ellipsoid"), or empty
};

struct CreateOptions
{
  /// Project title, kept in `app_meta` and as the GeoPackage description.
  std::string name;
};

enum class OpenMode
{
  read_only,
  read_write,
};

/// The outcome of `PRAGMA integrity_check` and `PRAGMA foreign_key_check`.
struct IntegrityReport
{
  bool ok = true;
  std::vector<std::string> problems;
};

class Project
{
public:
  /// Creates a new project file, of schema kSchemaVersion (the only one tnav writes: opening an
  /// older file read-write migrates it first). Throws StorageError if `file` exists or cannot be
  /// written.
  static Project create(const std::filesystem::path& file, const CreateOptions& options = {},
    const std::optional<ProjectCrs>& crs = std::nullopt);
  /// Opens a project. Checks the GeoPackage header, tnav's schema version (refusing a newer one
  /// and a file that is not a tnav project) and `PRAGMA quick_check`; in read-write mode, migrates
  /// an older schema forward (after a `VACUUM INTO` backup beside the file, removed on success).
  static Project open(const std::filesystem::path& file, OpenMode mode = OpenMode::read_write);

  ~Project();
  Project(Project&&) noexcept;
  Project& operator=(Project&&) noexcept;
  Project(const Project&) = delete;
  Project& operator=(const Project&) = delete;

  [[nodiscard]] const std::filesystem::path& file() const;
  /// The project's title (`CreateOptions::name`; empty when it has none).
  [[nodiscard]] std::string title() const;
  /// The schema version of the open file (kSchemaVersion after a read-write open).
  [[nodiscard]] int schema_version() const;

  /// Imports observations (and the session's reference points) in one transaction. Targets are
  /// positioned (with the session's active calibration, if any) as they are stored, computed on a
  /// worker thread of the call's own (joined before it returns) while it writes. Throws
  /// ParseError naming source, line, column and value for a bad row (a target named like a
  /// reference point, a duplicate) and StorageError for a file error; either way nothing is
  /// written.
  ImportResult import(std::span<const Sighting> sightings, std::span<const ReferencePoint> references,
    const ImportOptions& options);

  [[nodiscard]] std::vector<SessionInfo> sessions() const;
  /// Throws StorageError naming the session and the ones that exist when there is none by that name.
  [[nodiscard]] SessionInfo session(const std::string& name) const;

  /// The target features, in observation order, of one session or all, each with its derived shot
  /// (core `derive_shot`). With `raw`, the positions and figures are recomputed from the raw
  /// observations under the session's model as imported (and `calibrated` is false).
  /// Deleted shots are left out unless `with_deleted` (then they come with `deleted` set).
  [[nodiscard]] std::vector<TargetRow> targets(
    const std::optional<std::string>& session, bool raw = false, bool with_deleted = false) const;
  /// The named targets of one session or all (`name_targets` of `targets(session, raw)`).
  [[nodiscard]] std::vector<NamedTarget> named_targets(const std::optional<std::string>& session, bool raw = false) const;
  /// What `for_each_named_chunk` hands out: a chunk's shots and the named targets made of them
  /// (`name_targets` of the shots: each target's `rows` are indices into them). Returns false to stop.
  using NamedChunk = std::function<bool(std::span<const TargetRow> shots, std::span<const NamedTarget> targets)>;
  /// The named targets of `session`, the same ones in the same order as `named_targets(session,
  /// raw)` gives them, a chunk at a time so that the memory does not grow with the session: the
  /// shots are read in observation order a range of ids at a time, and a target comes in the chunk
  /// of its first shot with all its shots (a name shot again later is read by name). In one read
  /// transaction. A file older than schema 6 (no index of the shots by name) is one chunk.
  void for_each_named_chunk(const std::string& session, bool raw, const NamedChunk& each) const;
  /// The raw observations of `session` as `observations` gives them, in their order, a few
  /// thousand at a time (`each` returns false to stop), in one read transaction.
  void for_each_observation_chunk(
    const std::string& session, const std::function<bool(std::span<const Sighting>)>& each) const;
  /// How many named targets `session` has: its distinct target names (one index scan).
  [[nodiscard]] std::int64_t named_target_count(const std::string& session) const;
  /// The target feature of one observation, as `targets` gives it, or nothing when that observation
  /// has none (a reference sighting, or no such observation). Costs the same in a session of any size.
  [[nodiscard]] std::optional<TargetRow> target(std::int64_t observation_id) const;
  /// The raw observations of a session, as imported (for calibration); the deleted ones are left
  /// out unless `with_deleted`.
  [[nodiscard]] std::vector<Sighting> observations(const std::string& session, bool with_deleted = false) const;
  /// The observer set-up (station: 1, 2, ...) of each of `observations(session, with_deleted)`, in
  /// the same order: a target shot's as stored with it; a reference sighting's the station of its
  /// label, or the one whose time span holds it and that began within kStationRadius of its
  /// observer (the nearest); 0 when none (a file older than schema 6 has no stations).
  [[nodiscard]] std::vector<std::int64_t> observation_stations(const std::string& session, bool with_deleted = false) const;
  [[nodiscard]] std::vector<StoredReference> references(const std::optional<std::string>& session) const;

  /// Stores a calibration of `session` with its method, estimator report (JSON text) and the time
  /// (now), makes it the session's active calibration, and recomputes the session's targets from
  /// the raw observations with `tnav::apply` + `tnav::locate`; their figures under
  /// `calibrated_model` (kept with the calibration), or the session's model when none is given.
  /// One transaction. Returns its id.
  std::int64_t store_calibration(const std::string& session, const std::string& method,
    const Calibration& calibration, double residual_rms_m, const std::string& report_json,
    const std::optional<SensorModel>& calibrated_model = std::nullopt);
  /// Deactivates the session's calibration (kept in the history) and recomputes raw targets.
  void remove_calibration(const std::string& session);
  [[nodiscard]] std::optional<StoredCalibration> active_calibration(const std::string& session) const;
  [[nodiscard]] std::vector<StoredCalibration> calibrations(const std::string& session) const;
  /// Recomputes the session's targets with its active calibration (or none). Returns the count.
  std::int64_t recompute_targets(const std::string& session);

  /// `PRAGMA integrity_check` and `PRAGMA foreign_key_check`.
  [[nodiscard]] IntegrityReport check_integrity() const;

  // One shot at a time (tnav survey): a shot is stored with import() of one sighting, its own
  // transaction; these undo and relabel shots.

  /// The id of the newest observation of `session` (a target shot or a reference sighting), or
  /// nothing when it has none. Throws StorageError when there is no such session.
  [[nodiscard]] std::optional<std::int64_t> last_observation_id(const std::string& session) const;
  /// Removes one raw observation and what derives from it (its target feature, its observer
  /// position) in one transaction. Returns false (and writes nothing) when there is none with
  /// that id. A calibration computed from a removed reference sighting stays as it was stored.
  bool remove_observation(std::int64_t observation_id);
  /// Gives the target features named `from` in `session` the name `to`, in one transaction, and
  /// returns how many there were (0: none, nothing written). The raw observations keep the name
  /// they were shot under (they are immutable); targets, measures and exports read the new one.
  /// Throws UsageError when `to` is empty, names a reference point of the session or another
  /// target of it.
  std::int64_t rename_target(const std::string& session, const std::string& from, const std::string& to);

  // Deleting and restoring a shot or sighting of any run (schema 7, deletions.cpp). The
  // observation is never changed or removed: each delete or restore appends an entry to the
  // `deletions` log, and the latest entry of an observation decides.

  /// The sightings of `session` named `name` (target shots by their current name, reference
  /// sightings by theirs), in observation order, deleted or not.
  [[nodiscard]] std::vector<SightingState> sightings_named(const std::string& session, const std::string& name) const;
  /// The sighting of one observation, or nothing when there is no such observation.
  [[nodiscard]] std::optional<SightingState> sighting(std::int64_t observation_id) const;
  // A session whole (merge.cpp): what `tnav merge`, `push` and `pull` copy between projects.

  /// What is not derived of `session`: its observations (deleted ones too) with their sources,
  /// reported sigmas and shot names, its reference points, all its calibrations and its
  /// deletions log, in the order they were stored. Reads files of any schema.
  [[nodiscard]] SessionRecord record(const std::string& session) const;
  /// Writes `record` as a new session named `as` (which must not exist): its observations through
  /// `import` (the derived layers made as an import makes them), then its calibrations, deletions
  /// and renames as they were, and the session's targets recomputed under its active calibration.
  /// One transaction per part (a merge writes a file of its own, renamed into place at the end).
  void write_record(const SessionRecord& record, const std::string& as);
  /// Appends to the existing session `as` the calibrations and deletions of `record` that it does
  /// not have (a calibration is known by its method and time, a deletion by its observation,
  /// action, time and note), makes `record`'s active calibration the active one, and recomputes
  /// the session when anything was added. `record`'s observations must be the session's (the same
  /// `fingerprint`). Returns how many calibrations and deletions were added.
  std::pair<std::size_t, std::size_t> extend_record(const SessionRecord& record, const std::string& as);
  /// The project's id: a random UUID in `app_meta` (key `project_id`), made with the file and kept
  /// by its copies and merges into it (`tnav push` namespaces the project's rows by it); none for a
  /// file made before tnav kept one.
  [[nodiscard]] std::optional<std::string> project_id() const;
  /// `project_id`, after giving the file one when it has none (one transaction).
  std::string ensure_project_id();
  /// The project's CRS (ProjectCrs), none when it has none.
  [[nodiscard]] std::optional<ProjectCrs> crs() const;
  /// Sets the project's CRS, or removes it (none), with its gpkg_spatial_ref_sys row: a CRS with an
  /// identifier of its own gets that code as srs_id (organization and code as the identifier), any
  /// other the first free srs_id from 100000 (organization NONE). The row of the CRS it replaces
  /// goes, unless a layer uses it. One transaction.
  void set_crs(const std::optional<ProjectCrs>& crs);
  /// The rasters the project remembers for its scenes (ProjectGround); all empty when none.
  [[nodiscard]] ProjectGround ground() const;
  /// Remembers them (an empty field removes its key). One transaction.
  void set_ground(const ProjectGround& ground);
  /// A column of one of the project's tables: its name and declared type, upper case (INTEGER,
  /// DOUBLE, TEXT, DATETIME, BOOLEAN, POINT, LINESTRING).
  struct Column
  {
    std::string name;
    std::string type;
  };
  /// The columns of one of the project's tables (tnav's own, by its fixed name), in their order.
  [[nodiscard]] std::vector<Column> columns(std::string_view table) const;
  /// Reads `tables` (tnav's own tables, by their fixed names) one after another in one read
  /// transaction: `columns` once a table, then `row` for each of its rows in rowid order, each
  /// value as text: integers, doubles in their shortest form that reads back the same, NULL as
  /// none, a geometry as the hex of its WKB (the GeoPackage header taken off).
  void read_tables(std::span<const std::string_view> tables,
    const std::function<void(std::string_view table, std::span<const Column> columns)>& columns,
    const std::function<void(std::span<const std::optional<std::string>> values)>& row) const;
  /// The rows of one table as `write_tables` takes them: `row(values)` once a row, the values in
  /// the order of the table's columns, each as text as `read_tables` gives them (a boolean may
  /// also be `t` or `f`; a geometry is the hex of its ISO WKB, a Point Z or a LineString Z).
  using RowSink = std::function<void(std::span<const std::optional<std::string>> values)>;
  /// The inverse of `read_tables`, for rows read back from elsewhere (`tnav pull`): for each of
  /// `tables` (tnav's own, by their fixed names, in an order their foreign keys allow), `fill`
  /// is called once with the table's columns and a sink it hands the rows to; every row is
  /// inserted as it is, in one transaction. A value that is not of its column's type is a
  /// StorageError naming the table, the column and the value, and nothing is written. The rows
  /// are not checked against each other: derived layers written this way are only as consistent
  /// as the rows given (a caller that writes part of them reads only `record`s back).
  void write_tables(std::span<const std::string_view> tables,
    const std::function<void(std::string_view table, std::span<const Column> columns, const RowSink& row)>& fill);
  /// Writes a consistent copy of the whole file to `file` (new or empty) with SQLite's `VACUUM INTO`.
  void copy_to(const std::filesystem::path& file) const;

  /// Deletes (`deleted`) or restores one observation's shot or sighting: appends an entry (now,
  /// `note`) to the log and rewrites its named target, track and shot flags (`refresh_named`),
  /// one transaction. A deleted shot stays in the `shots` layer with the flag `deleted` and is left
  /// out of its named target; a deleted reference sighting is left out of `observations`, so of the
  /// next calibration (a stored calibration stays as it was). Returns false, writing nothing, when
  /// the observation already is in that state; throws StorageError when there is no such observation.
  bool set_deleted(std::int64_t observation_id, bool deleted, const std::string& note = {});
  /// The log of deletions and restores of one session or all, oldest first (empty before schema 7).
  [[nodiscard]] std::vector<DeletionEntry> deletions(const std::optional<std::string>& session) const;

private:
  struct Impl;
  explicit Project(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

} // namespace tnav::storage
