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

#include <filesystem>
#include <span>
#include <string>

namespace tnav::ops
{

/// The options of `snapshot`, as typed.
struct SnapshotCommandOptions
{
  std::string source;     ///< subcommand: FILE.gpkg or OBS.csv
  std::string session;    ///< subcommand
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
  SensorOptions sensor;
  GroundOptions ground;
};

/// The definition of `snapshot`: -o/--out, --size, --view, --ellipsoids, --one-sigma, --raw,
/// --no-labels, -v and the sensor options; the subcommand adds its SOURCE, --session and
/// --references, the shell takes the file and the view as words too (`snapshot OUT.png top`).
void define_snapshot(CLI::App& cmd, SnapshotCommandOptions& options, Front front);

/// The PNG to write (-o or the shell's word; a UsageError when there is none or both).
[[nodiscard]] std::filesystem::path snapshot_output(const SnapshotCommandOptions& options);
/// The picture's size and scene options (UsageError naming --size or --view).
[[nodiscard]] viz::SnapshotOptions snapshot_options(const SnapshotCommandOptions& options);
/// Whether any option beyond the output was given (the shell's window takes none: its picture is
/// the window as shown).
[[nodiscard]] bool picture_options_given(const SnapshotCommandOptions& options);

/// Renders `scene` and writes it to the output through `write_file` (never over a file of `keep`);
/// with -v, prints the timings and the renderer. Returns the picture's options.
viz::SnapshotOptions write_snapshot(
  const LoadedScene& scene, const SnapshotCommandOptions& options, std::span<const KeptFile> keep);

} // namespace tnav::ops
