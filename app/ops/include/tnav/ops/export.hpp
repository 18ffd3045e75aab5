#pragma once
/// @file
/// Exporting targets and tracks (CSV, GeoJSON, KML, Cursor-on-Target): the operation and the one
/// CLI11 definition of `tnav export` and the survey shell's `export` (command.hpp).

#include <tnav/ops/command.hpp>
#include <tnav/ops/crs_output.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/storage/export.hpp>
#include <tnav/storage/project.hpp>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tnav::ops
{

/// The tracks of the sessions (one, or every one) among `rows` (`Project::targets` of the same
/// sessions), as the storage library's export takes them: the smoothed estimate at every shot (what
/// `tnav targets --track NAME` lists), calibrated as the targets are.
[[nodiscard]] std::vector<storage::TrackRow> export_tracks(const storage::Project& project,
  std::span<const storage::TargetRow> rows, const std::optional<std::string>& session);

/// What an export wrote.
struct ExportCounts
{
  std::size_t targets = 0;
  std::size_t tracks = 0;
  bool tracks_written = false; ///< the format carries tracks (not Cursor-on-Target) and there were some
};

/// Writes the targets and tracks of `session` (none: every session) to `out` in `format`, through
/// `write_file` (never over the project file itself); Cursor-on-Target by `write_cot_events` (one
/// event per named target, so `shots` is a UsageError there). Throws storage::StorageError for an
/// unknown session: it is an error, not an empty file.
ExportCounts export_project(const storage::Project& project, const std::optional<std::string>& session,
  storage::ExportFormat format, const std::filesystem::path& out, bool shots = false,
  storage::CsvCells cells = storage::CsvCells::neutralised, const storage::ExportPositions& positions = {});

/// The Cursor-on-Target events of `session` (none: every session): one per named target, its uid
/// made from the project's key and the name (storage `cot_events`). What `export --format cot`
/// writes and `cot-send` sends.
/// `geoid` gives the height above the geoid in each event's detail (EGM96 when null).
[[nodiscard]] std::vector<storage::CotEvent> project_cot_events(
  const storage::Project& project, const std::optional<std::string>& session, const Geoid* geoid = nullptr);

/// Writes `events` to `out`: a TAK data package when `out` ends in `.zip` or `.dpk` (through
/// `write_file`), else a directory of `UID.cot` files (a new directory is filled beside it under a
/// temporary name and renamed into place; into an existing one, each file is written whole).
void write_cot_events(const std::filesystem::path& out, std::span<const storage::CotEvent> events,
  std::string_view project, std::span<const KeptFile> keep);

/// The options of `export`, as typed.
struct ExportOptions
{
  std::string file;       ///< subcommand
  std::string session;    ///< subcommand: only this session
  std::string format;     ///< --format
  std::string out;        ///< -o, --output
  std::string format_word; ///< the shell: `export FORMAT OUT`
  std::string out_word;
  bool shots = false;     ///< --shots: every shot instead of one feature per named target
  bool raw_csv = false;    ///< --raw-csv: CSV text cells as stored (storage::CsvCells::raw)
  CrsOptions crs;         ///< --crs (the CSV's x, y, z), --geoid (KML's altitudes), --strict-crs
};

/// The definition of `export`: --format and -o/--output; the subcommand adds FILE and --session,
/// the shell takes the format and the file as words too (`export geojson OUT`).
void define_export(CLI::App& cmd, ExportOptions& options, Front front);

/// Exports as the options say and prints what was written ("wrote N targets and M tracks to OUT").
void run_export(const storage::Project& project, const std::optional<std::string>& session, const ExportOptions& options);

} // namespace tnav::ops
