#pragma once
/// @file
/// Where `snapshot` and `view` get their scene: an observation CSV (a quick look, no project
/// needed) or a session of a project file (FILE.gpkg). The app reads the storage library's rows and
/// hands the viz library core values (viz does not know SQLite).

#include <tnav/core/shot.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>
#include <tnav/viz/scene.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tnav::ops
{

/// Above this many named targets the scene of a session is thinned to what can be drawn in
/// seconds (snapshot, view): every target within kSceneNearRadius metres (horizontally) of its
/// station or of a reference point, up to half this many, and an even sample of the others
/// (every k-th in the order of their first shots), so that at most this many are drawn. The
/// scene says how many it holds of how many (`SceneData::targets_in_session`, `thinned`).
inline constexpr std::size_t kSceneTargetLimit = 100000;
inline constexpr double kSceneNearRadius = 100.0;

/// What to load and how.
struct SceneRequest
{
  std::string source;                 ///< OBS.csv or FILE.gpkg
  /// The session's name. CSV: the name shown (default: the file's stem). Project: the session to
  /// load (default: the only one; with several, a UsageError listing them).
  std::string session;
  std::string references;             ///< CSV only: a reference point CSV, known positions to draw
  /// When set, each target gets its covariance: under this model for a CSV; for a project, under
  /// the session's own model (calibrated for calibrated targets), the one its stored figures use.
  std::optional<SensorModel> model;
  /// Project only: show the raw (uncalibrated) positions of calibrated targets, and track the raw
  /// shots. The scene still carries both positions (the viewer's `r` key switches).
  bool raw = false;
};

/// A scene and the errors of each of its targets' estimates (same order: core shot.hpp
/// `EstimateErrors`, the shot's for a CSV, the named target's for a project), which the viewer's
/// measurement uses.
struct LoadedScene
{
  viz::SceneData scene;
  std::vector<EstimateErrors> target_errors;

  /// The covariance of (to - from) of two of its targets (core `difference_covariance`), as the
  /// viewer's `difference_covariance` option takes it.
  [[nodiscard]] std::optional<Covariance3> difference(std::size_t from, std::size_t to) const;
};

/// Loads the scene. Throws tnav::Error with a message naming the file, or UsageError when the kind
/// of source is not known or not available in this build.
[[nodiscard]] LoadedScene load_scene(const SceneRequest& request);

/// The scene of several sources, or of several sessions (`tnav view A.gpkg B.gpkg`, `--session`
/// repeated); `common` gives the references, the model and `raw` (its source and session are not
/// used). One source and at most one session is load_scene's scene, unchanged. Otherwise each
/// session is found by the one pairing rule, with no parsing of the paths:
/// - no --session: each project shows its only session (choose_session: with several, a
///   UsageError naming the file and listing them), each CSV its own (named by the file's stem);
/// - --session S...: every name is looked up in every project given, and a project shows those of
///   the names it holds, in the order they were given; a name no project holds, or a project that
///   holds none of the names, is an error naming the file(s) and their sessions. A CSV is named by
///   its stem (--session names project sessions), and --session with no project is a UsageError.
/// Sources come in the order given (a file given twice is a UsageError); --references goes with
/// one CSV only. The sessions are then joined by merge_scenes.
[[nodiscard]] LoadedScene load_scenes(
  const std::vector<std::string>& sources, const std::vector<std::string>& sessions, const SceneRequest& common);

/// The source whose rasters a scene of several shows (add_scene_ground): the first project given,
/// else the first source.
[[nodiscard]] std::string ground_source(const std::vector<std::string>& sources);

/// Several sessions' scenes as one (`files[k]` the file scene k was read from): one ENU frame, the
/// first's origin (every position is geodetic, so each is put in it by the frame's own
/// conversion, not shifted); every observer, reference point, target and track tagged with its
/// session (SceneData::sessions: name, file, calibration line); a target's station index moved
/// with its session's stations. A name that occurs in more than one session, among targets (and
/// their tracks) or among reference points, is shown as "NAME (SESSION)" in each of them, or
/// "NAME (SESSION, FILE)" when two sessions of that name are shown. The target errors keep their
/// order and each session's set-ups are renumbered apart, so two targets of different sessions
/// share no error in core `difference_covariance` (sessions share no set-up or fix).
[[nodiscard]] LoadedScene merge_scenes(std::vector<LoadedScene> scenes, const std::vector<std::string>& files);

/// The scene of an observation CSV: one station per distinct observer position (its heading that
/// of its first shot); each target name becomes one target, and a name shot at
/// several times also a track (its shots through the Kalman filter and RTS smoother of
/// tnav/core/track.hpp; the last row of a name is its target); reference sightings are drawn where
/// the references file says they are, or where they were located when there is none.
[[nodiscard]] LoadedScene scene_from_observations_csv(const SceneRequest& request);

/// The scene of one session of a project file: its stations (from the raw observations, corrected
/// by the active calibration unless `raw`), reference points (their known positions), targets
/// (calibrated, with their raw position beside), each target's ENU covariance (when
/// `request.model` is set) from its derived shot (core `shot_covariance`: the project stores
/// CE90, LE90 and SEP of that same covariance), its tracks, and the overlay's calibration line. Throws UsageError when no session is named and the project has several (the message lists
/// them) or `references` is given; storage::StorageError for an unknown session (likewise listed) or
/// a file that is not a tnav project; tnav::Error when the project has no session.
[[nodiscard]] LoadedScene scene_from_project(const SceneRequest& request);

/// The scene of one session of an open project, as scene_from_project describes it; `raw` draws
/// the uncalibrated positions, `covariances` adds each target's covariance.
[[nodiscard]] LoadedScene scene_of_session(
  const storage::Project& project, const storage::SessionInfo& session, bool raw, bool covariances);
/// The same for the session named `session`; one that does not exist yet (a survey before its
/// first shot) gives an empty scene of that name.
[[nodiscard]] LoadedScene scene_of_session(
  const storage::Project& project, const std::string& session, bool raw, bool covariances);

} // namespace tnav::ops
