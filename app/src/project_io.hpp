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

namespace tnav::app
{

/// Opens `file` as a tnav project; read-only when `write` is false.
[[nodiscard]] storage::Project open_project(const std::string& file, bool write);

/// `{"name", "session", "time", "lat", "lon", "h", "enu", "ce90", "le90", "sep", "calibrated",
/// "calibration_id"}` (null for unknown figures).
[[nodiscard]] nlohmann::ordered_json target_json(const storage::TargetRow& t);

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

/// The tracks among `sightings`: every target name shot at two or more times (names in order of
/// first appearance), each through `track_target` in the frame at `origin`. A name whose shots
/// share a time cannot be filtered (track_target refuses it) and is left out.
[[nodiscard]] std::vector<NamedTrack> tracks_of(std::span<const Sighting> sightings, const Geodetic& origin,
  const std::string& session);

/// The tracks of a project's session (`tnav targets --track NAME` lists one): its target shots,
/// corrected with the session's active calibration unless `raw`, in the session's frame.
[[nodiscard]] std::vector<NamedTrack> session_tracks(const storage::Project& project,
  const storage::SessionInfo& session, bool raw);

} // namespace tnav::app
