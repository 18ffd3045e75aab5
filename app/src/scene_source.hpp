#pragma once
/// @file
/// Where `snapshot` and `view` get their scene: today an observation CSV; a project file
/// (FILE.gpkg) is the second source, added beside it once the storage library is on main.

#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/viz/scene.hpp>

#include <optional>
#include <string>
#include <vector>

namespace tnav::app
{

/// What to load and how.
struct SceneRequest
{
  std::string source;                 ///< OBS.csv (or FILE.gpkg, not yet supported)
  std::string session;                ///< the session's name; default: the CSV's file stem
  std::string references;             ///< optional reference point CSV: known positions to draw
  std::optional<SensorModel> model;   ///< when set, each target gets its covariance under it
};

/// A scene and the observation behind each of its targets (same order), which the viewer's
/// measurement uses for the covariance of a difference.
struct LoadedScene
{
  viz::SceneData scene;
  std::vector<Observation> target_observations;
};

/// Loads the scene. Throws tnav::Error with a message naming the file, or UsageError when the kind
/// of source is not known or not available in this build.
[[nodiscard]] LoadedScene load_scene(const SceneRequest& request);

/// The scene of an observation CSV: one station per distinct observer position (its heading that
/// of its first shot); each target name becomes one target, and a name shot at
/// several times also a track (the last row of a name is its target); reference sightings are drawn where the references file says they
/// are, or where they were located when there is none.
[[nodiscard]] LoadedScene scene_from_observations_csv(const SceneRequest& request);

} // namespace tnav::app
