#pragma once
/// @file
/// The scene of one session of a project file (for `tnav survey`'s window and snapshots).

#include "scene_source.hpp"

#include <tnav/storage/project.hpp>

#include <string>

namespace tnav::app
{

/// The session's scene: one station per distinct observer position (0.5 m apart), its reference
/// points, each target name as one target at its latest fix (calibrated or raw, with the raw
/// position beside a calibrated one) and its covariance under `model` (of the corrected
/// observation), and a track for a name shot more than once. A session that does not exist yet
/// gives an empty scene named `session`.
[[nodiscard]] LoadedScene scene_from_project(
  const storage::Project& project, const std::string& session, const SensorModel& model);

} // namespace tnav::app
