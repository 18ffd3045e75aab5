#pragma once
/// @file
/// What the project subcommands share: opening the project file, the JSON of a target, and the
/// tracks of moving targets.

#include <tnav/core/geodesy.hpp>
#include <tnav/core/track.hpp>
#include <tnav/storage/project.hpp>

#include <nlohmann/json.hpp>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tnav::ops
{

/// Opens `file` as a tnav project; read-only when `write` is false.
[[nodiscard]] storage::Project open_project(const std::string& file, bool write);

/// `{"name", "session", "time", "lat", "lon", "h", "enu", "ce90", "le90", "sep", "calibrated",
/// "calibration_id"}` (null for unknown figures).
[[nodiscard]] nlohmann::ordered_json target_json(const storage::TargetRow& t);
/// A named target as `targets --json` prints it: the keys of `target_json` (its time the last
/// shot's) with its motion (given or decided), shots, shots used, first and last time and the
/// global test of its shots (chi_square, dof, chi_square_limit).
[[nodiscard]] nlohmann::ordered_json named_target_json(const storage::NamedTarget& t);

/// One moving target's track: its shots through core's constant-velocity Kalman filter and RTS
/// smoother (tnav/core/track.hpp), in the ENU frame at `origin`.
struct NamedTrack
{
  std::string session;
  std::string name;
  bool calibrated = false; ///< the shots were corrected with the session's active calibration
  Geodetic origin;         ///< of the frame the track's ENU states are in
  Track track;
};

/// The session a command works on: `requested` when given (a StorageError listing the sessions
/// when there is none by that name); else the only one; a UsageError listing them when there are
/// several, a tnav::Error when there is none. One rule for every command.
[[nodiscard]] storage::SessionInfo choose_session(const storage::Project& project, const std::string& requested);

/// `'a', 'b'`: names as the messages list them (empty: an empty string).
[[nodiscard]] std::string quoted_list(const std::vector<std::string>& names);

/// The names of `project`'s sessions as `quoted_list` gives them, or `none`.
[[nodiscard]] std::string session_list(const storage::Project& project);

/// The tracks among `sightings`: every moving target (core `estimate_target`: the motion given,
/// or decided from its shots), names in order of first appearance, tracked in the frame at
/// `origin`, each shot under its model (`models`, one per sighting, or empty: the paper's) and
/// of its set-up (`setups`, one per sighting, or empty: one set-up). A name whose shots share a
/// time cannot be filtered and is left out.
[[nodiscard]] std::vector<NamedTrack> tracks_of(std::span<const Sighting> sightings,
  std::span<const SensorModel> models, std::span<const std::int64_t> setups, const Geodetic& origin,
  const std::string& session);

/// The tracks of a session's target rows (`Project::targets` of one session): each shot's
/// corrected observation under its model (the rows' derived shots), under the targets' current
/// names, in the session's frame.
[[nodiscard]] std::vector<NamedTrack> session_tracks(
  std::span<const storage::TargetRow> rows, const storage::SessionInfo& session);
/// The same, reading the rows (`raw`: uncalibrated).
[[nodiscard]] std::vector<NamedTrack> session_tracks(const storage::Project& project,
  const storage::SessionInfo& session, bool raw);

} // namespace tnav::ops
