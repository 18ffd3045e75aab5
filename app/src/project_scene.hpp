#pragma once
/// @file
/// The scene of one session of a project file (for `tnav survey`'s window and snapshots).

#include "scene_source.hpp"

#include <tnav/storage/project.hpp>

#include <string>

namespace tnav::app
{

/// The session's scene, as `tnav snapshot FILE.gpkg --ellipsoids` draws it (scene_of_session, with
/// the covariances); a session that does not exist yet gives an empty scene named `session`.
[[nodiscard]] LoadedScene scene_from_project(const storage::Project& project, const std::string& session);

} // namespace tnav::app
