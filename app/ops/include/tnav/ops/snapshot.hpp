#pragma once
/// @file
/// A picture of a session, rendered off-screen: the one CLI11 definition of `tnav snapshot` and the
/// survey shell's `snapshot` (command.hpp), and the writing of the PNG (through `write_file`).

#include <tnav/ops/command.hpp>
#include <tnav/ops/ground.hpp>
#include <tnav/ops/scene_source.hpp>
#include <tnav/ops/sensor_options.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/viz/render.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace tnav::ops
{

/// The options of `snapshot`, as typed.
struct SnapshotCommandOptions
{
  std::vector<std::string> sources;  ///< subcommand: FILE.gpkg or OBS.csv, one or more
  std::vector<std::string> sessions; ///< subcommand: --session, may repeat (load_scenes's rule)
  std::string references; ///< subcommand, with an observation CSV
  std::string out;        ///< -o, --out
  std::string size;       ///< --size (empty: the default)
  std::string view;       ///< --view (empty: iso)
  std::string out_word;   ///< the shell: `snapshot OUT.png [VIEW]`
  std::string view_word;
  bool ellipsoids = false;
  bool one_sigma = false;
  bool raw = false;
  bool no_labels = false;
  bool verbose = false;
  bool json = false;      ///< subcommand: --json, what the picture shows (snapshot_json)
  SensorOptions sensor;
  GroundOptions ground;
};

/// The definition of `snapshot`: -o/--out, --size, --view, --ellipsoids, --one-sigma, --raw,
/// --no-labels, -v and the sensor options; the subcommand adds its SOURCE... (several: one scene,
/// scene_source.hpp load_scenes), --session (may repeat) and --references, the shell takes the file and the view as words too (`snapshot OUT.png top`).
void define_snapshot(CLI::App& cmd, SnapshotCommandOptions& options, Front front);

/// The PNG to write (-o or the shell's word; a UsageError when there is none or both).
[[nodiscard]] std::filesystem::path snapshot_output(const SnapshotCommandOptions& options);
/// The picture's size and scene options (UsageError naming --size or --view).
[[nodiscard]] viz::SnapshotOptions snapshot_options(const SnapshotCommandOptions& options);
/// Whether any option beyond the output was given (the shell's window takes none: its picture is
/// the window as shown).
[[nodiscard]] bool picture_options_given(const SnapshotCommandOptions& options);

/// What a picture shows, as `snapshot --json` prints it: {"out", "sessions": [{"name", "file",
/// "targets", "stations", "references", "tracks"}], "targets": [{"name" (as labelled), "session",
/// "file", "lat", "lon", "h" (the position drawn), "calibrated", and with a covariance "ce90",
/// "le90"}]}. `files`: the sources, for a scene of one session (SceneData::sessions empty).
[[nodiscard]] nlohmann::ordered_json snapshot_json(
  const LoadedScene& scene, const viz::SnapshotOptions& options, const std::filesystem::path& out,
  const std::vector<std::string>& files);

/// Renders `scene` and writes it to the output through `write_file` (never over a file of `keep`);
/// with -v, prints the timings and the renderer. Returns the picture's options.
viz::SnapshotOptions write_snapshot(
  const LoadedScene& scene, const SnapshotCommandOptions& options, std::span<const KeptFile> keep);

} // namespace tnav::ops
