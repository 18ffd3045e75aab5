#pragma once
/// @file
/// Private to tnav_storage: `Project::Impl` (the connection and what is known of the open file)
/// and the row readers the Project's files share. Where the Project's members live:
///
/// - project.cpp: create, open (checks, migrations), the queries, calibrations, undo and rename;
/// - deletions.cpp: deleting and restoring a shot or sighting (the `deletions` log, schema 7);
/// - import.cpp: `Project::import` and its stages (validate, session, names, duplicates, write);
/// - derive.cpp: the targets and their figures (core shot.hpp through the batch path, the
///   `TargetChunks` worker of an import), the recompute, and the target rows handed out.

#include "schema.hpp"
#include "sqlite.hpp"

#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/named_target.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/geometry.hpp>
#include <tnav/storage/project.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tnav::storage
{

namespace detail
{

/// The measured columns of `observations`, in the order `read_observation` reads them.
inline constexpr std::string_view kObservationColumns = "time, lat, lon, h, heading, pitch, roll, range";

/// The observation in the eight columns from `first` on (kObservationColumns).
[[nodiscard]] Observation read_observation(const Statement& s, int first);
/// The reported 1-sigmas in the five columns from `first` on (NULL: NaN, nothing reported).
[[nodiscard]] ShotSigma read_reported(const Statement& s, int first);
/// The calibration in the six columns from `first` on (heading, pitch, scale, offset e, n, u).
[[nodiscard]] Calibration read_calibration(const Statement& s, int first);
/// The 14 sensor model columns from `first` on (kSensorColumns).
[[nodiscard]] std::array<double, 14> read_sensor_values(const Statement& s, int first);
/// The reported sigma columns, comma-separated (kReportedSigmaColumns).
[[nodiscard]] std::string reported_column_list();

/// Binds the PointZ blob of `g` (copied) to a Statement parameter or a BatchInsert column.
template <typename Target>
void bind_point(Target& s, int index, const Geodetic& g)
{
  const auto blob = point_z_blob(g);
  s.bind_blob(index, blob.data(), static_cast<int>(blob.size()));
}

struct ImportInput;
struct ImportSession;

/// More names than this, and refresh_named rewrites the whole session's named targets.
inline constexpr std::size_t kRefreshByName = 256;

/// The estimate of a named target of several shots (core `estimate_target`), and its position in
/// the session frame: what `name_targets` makes of its rows and an import of the shots it derived.
void estimate_named(NamedTarget& target, std::span<const TargetShot> shots, const LocalFrame& frame);

/// What became of a shot in its named target's estimate: the shots layer's residual_m, test and flag.
struct ShotResult
{
  std::int64_t fid = 0;
  double residual = 0;
  double test = 0;
  std::string_view flag;
};

/// What became of each shot of the targets of several shots of `named`; `fids[k]`: the shot fid of
/// row k of what `named` was made from.
[[nodiscard]] std::vector<ShotResult> shot_results(std::span<const NamedTarget> named, std::span<const std::int64_t> fids);

/// Writes the `targets` rows of `named` (one session's; `frame`: the session frame) and the `tracks`
/// rows of the moving ones, their extents added to the bounds.
void write_named(Connection& db, std::span<const NamedTarget> named, const LocalFrame& frame, Bounds& target_bounds,
  Bounds& track_bounds);

} // namespace detail

/// An active calibration: its id and values.
using ActiveCalibration = std::pair<std::int64_t, Calibration>;

/// The rows of a session that `Project::sessions` counts.
struct SessionCounts
{
  std::int64_t observations = 0;
  std::int64_t targets = 0;
  std::int64_t references = 0;
};

struct Project::Impl
{
  detail::Connection db;
  std::filesystem::path file;
  /// The schema of the open file: kSchemaVersion once open read-write (opening migrates), maybe
  /// older read-only. Only reads meet an older schema.
  int schema = 0;
  bool read_only = false;

  /// The sessions' counts, kept between calls of `Project::sessions`: counting reads every row of
  /// a session, so they are counted once, then kept up to date by this Project's own writes
  /// (`counted`), and counted again when `PRAGMA data_version` says another connection wrote.
  struct Counts
  {
    std::int64_t data_version = 0;
    std::map<std::int64_t, SessionCounts> sessions;
  };
  mutable std::optional<Counts> counts;

  Impl(const std::filesystem::path& path, int flags, bool ro);

  /// Rollback journal, fully synced (docs/user-guide.md, the project file).
  void set_write_pragmas();
  [[nodiscard]] std::string where() const { return file.string(); }
  /// Throws StorageError when the open is read-only.
  void check_writable() const;

  /// The id of the session `name`; throws StorageError naming the sessions there are.
  [[nodiscard]] std::int64_t session_id(const std::string& name) const;
  [[nodiscard]] Geodetic session_origin(std::int64_t id) const;
  /// The session's active calibration, if any.
  [[nodiscard]] std::optional<ActiveCalibration> active(std::int64_t session) const;
  /// The sensor model of a session (the paper's before schema 3 or when a column is NULL).
  [[nodiscard]] SensorModel session_model(std::int64_t id) const;
  /// The model after the calibration `id`, if it was stored with one.
  [[nodiscard]] std::optional<SensorModel> calibration_model(std::int64_t id) const;
  /// The bias epochs of calibration `id` of method "track" (its report's `track` array, in time
  /// order); empty for the other methods. Throws StorageError when a track calibration's report
  /// has none.
  [[nodiscard]] std::vector<BiasEstimate> calibration_track(std::int64_t id) const;
  /// The set-ups calibrated on their own of calibration `id` (its report's `station_calibrations`), in
  /// station order.
  [[nodiscard]] std::vector<StationCalibration> calibration_stations(std::int64_t id) const;
  /// `c.track` and `c.stations` of calibration `id`, from its report.
  void read_calibration_report(std::int64_t id, Calibration& c) const;
  /// What holds for the shots of a session: its model, its active calibration and the model after it.
  [[nodiscard]] SessionModels session_models(std::int64_t session, const std::optional<ActiveCalibration>& cal) const;

  /// Every session's counts, inside the caller's transaction, which has read already (so that
  /// `data_version` is the one of what it reads).
  [[nodiscard]] const std::map<std::int64_t, SessionCounts>& session_counts() const;
  /// After this connection committed rows added to a session (or removed: negative counts).
  void counted(std::int64_t session, const SessionCounts& delta);

  // import.cpp

  /// Project::import's session stage: the session found or created, and what holds for its shots.
  [[nodiscard]] detail::ImportSession import_session(const detail::ImportInput& in);

  // derive.cpp

  /// The target rows `where` selects (a WHERE clause on `targets t` with at most one parameter,
  /// `key`), in observation order, each with its derived shot; `raw` as Project::targets.
  [[nodiscard]] std::vector<TargetRow> target_rows(std::string_view where, std::optional<std::int64_t> key, bool raw,
    const std::optional<std::string>& name = std::nullopt) const;
  /// Recomputes the targets of a session from its raw observations under its active calibration,
  /// inside the caller's transaction (a write: the file is at kSchemaVersion). Returns their count.
  std::int64_t recompute(std::int64_t session);
  /// Rewrites the named targets (and tracks, and the shots' residuals and flags) of `session`:
  /// of the names given, or of all its names (also when more than detail::kRefreshByName are
  /// given: the whole session is then cheaper than a lookup a name). Inside the caller's
  /// transaction.
  void refresh_named(std::int64_t session, const std::optional<std::vector<std::string>>& names);
  /// The stations of a session's observations, from scratch (the `stations` rows and each shot's
  /// station), as an import finds them (import.cpp `assign_stations`).
  void find_stations(std::int64_t session);
  /// The per-shot table: `shots` from schema 6 on, `targets` before.
  [[nodiscard]] std::string_view shot_table() const { return schema >= 6 ? "shots" : "targets"; }
  /// An SQL expression, 1 when the observation whose id is the expression `observation_id` is
  /// deleted now (the latest entry of the `deletions` log, schema 7), else 0.
  [[nodiscard]] std::string deleted_sql(std::string_view observation_id) const;
  /// The sightings `where` selects (a condition on `observations o` and its shot `t`, with the
  /// parameters ?1 = `key` and ?2 = `name`), in observation order (deletions.cpp).
  [[nodiscard]] std::vector<SightingState> sightings(
    std::string_view where, std::int64_t key, const std::optional<std::string>& name = std::nullopt) const;
};

} // namespace tnav::storage
