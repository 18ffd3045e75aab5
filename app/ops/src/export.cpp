#include <tnav/ops/export.hpp>

#include <tnav/ops/measure_report.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/track.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>

namespace tnav::ops
{

std::vector<storage::TrackRow> export_tracks(const storage::Project& project,
  std::span<const storage::TargetRow> rows, const std::optional<std::string>& only)
{
  std::vector<storage::TrackRow> out;
  for (const storage::SessionInfo& s : project.sessions())
  {
    if (only && s.name != *only)
    {
      continue;
    }
    for (const NamedTrack& t : session_tracks(rows, s))
    {
      const LocalFrame frame(t.origin);
      storage::TrackRow row{t.name, t.session, t.calibrated, {}};
      for (std::size_t i = 0; i < t.track.smoothed.size(); ++i)
      {
        const TrackEpoch& e = t.track.smoothed[i];
        row.epochs.push_back({e.time, frame.geodetic(e.position_enu()), e.speed(), e.speed_sigma(), e.course(),
          e.course_sigma(), t.track.filtered[i].gated});
      }
      out.push_back(std::move(row));
    }
  }
  return out;
}

std::vector<storage::CotEvent> project_cot_events(
  const storage::Project& project, const std::optional<std::string>& session, const Geoid* geoid)
{
  if (session)
  {
    (void)project.session(*session);
  }
  const std::vector<storage::TargetRow> shot_rows = project.targets(session);
  const std::vector<storage::TrackRow> tracks = export_tracks(project, shot_rows, session);
  const LatestTargets named(shot_rows);
  return storage::cot_events(named.rows, tracks, storage::cot_project_key(project.title(), project.file()), geoid);
}

namespace
{

bool is_package(const std::filesystem::path& out)
{
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".zip" || ext == ".dpk";
}

void write_cot_files(const std::filesystem::path& dir, std::span<const storage::CotEvent> events, std::span<const KeptFile> keep)
{
  for (const storage::CotEvent& e : events)
  {
    write_file(dir / (e.uid + ".cot"), [&](PendingFile& f) { f.stream() << e.xml; }, keep);
  }
}

} // namespace

void write_cot_events(const std::filesystem::path& out, std::span<const storage::CotEvent> events,
  std::string_view project, std::span<const KeptFile> keep)
{
  namespace fs = std::filesystem;
  if (is_package(out))
  {
    write_file(out, [&](PendingFile& f) { storage::write_cot_package(f.path(), events, project); }, keep);
    return;
  }
  std::error_code ec;
  const fs::file_status status = fs::status(out, ec);
  if (fs::is_directory(status))
  {
    write_cot_files(out, events, keep);
    return;
  }
  if (fs::exists(status))
  {
    throw Error(fmt::format("{}: exists and is not a directory (expected OUT.zip for a TAK data package, or a "
                            "directory for one .cot file per target)", out.string()));
  }
  // A new directory: filled under a temporary name beside it, then renamed, so it is whole or absent.
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::string pattern = (parent / fmt::format(".{}.tmp-XXXXXX", out.filename().string())).string();
  if (::mkdtemp(pattern.data()) == nullptr)
  {
    throw Error(fmt::format("{}: cannot create the directory: {} (expected a writable folder)", out.string(),
      std::strerror(errno)));
  }
  const fs::path pending(pattern);
  try
  {
    write_cot_files(pending, events, keep);
    fs::permissions(pending, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
      fs::perms::others_read | fs::perms::others_exec);
    fs::rename(pending, out);
  }
  catch (const fs::filesystem_error& e)
  {
    fs::remove_all(pending, ec);
    throw Error(fmt::format("{}: writing the directory failed: {} (expected a writable folder)", out.string(),
      e.code().message()));
  }
  catch (...)
  {
    fs::remove_all(pending, ec);
    throw;
  }
}

ExportCounts export_project(const storage::Project& project, const std::optional<std::string>& session,
  storage::ExportFormat format, const std::filesystem::path& out, bool shots, storage::CsvCells cells,
  const storage::ExportPositions& positions)
{
  const KeptFile keep[] = {{project.file(), "the project file"}};
  if (format == storage::ExportFormat::cot)
  {
    if (shots)
    {
      throw UsageError("--shots: a Cursor-on-Target export holds one event per named target, whose uid is the "
                       "target's (expected no --shots with --format cot)");
    }
    const std::vector<storage::CotEvent> events = project_cot_events(project, session, positions.geoid);
    write_cot_events(out, events, storage::cot_project_key(project.title(), project.file()), keep);
    return {events.size(), 0, false};
  }
  check_output(out, keep);
  if (session)
  {
    (void)project.session(*session); // an unknown session is an error, not an empty file
  }
  const std::vector<storage::TargetRow> shot_rows = project.targets(session);
  const std::vector<storage::TrackRow> tracks = export_tracks(project, shot_rows, session);
  // One feature per named target (its estimate, as `targets` lists it), or every shot.
  const LatestTargets named(shot_rows);
  const std::span<const storage::TargetRow> targets = shots ? std::span(shot_rows) : std::span(named.rows);
  write_file(out, [&](PendingFile& f) { storage::write(f.stream(), format, targets, tracks, cells, positions); }, keep);
  return {targets.size(), tracks.size(), !tracks.empty()};
}

void define_export(CLI::App& cmd, ExportOptions& o, Front front)
{
  cmd.description("Export the targets and tracks as CSV, GeoJSON (RFC 7946), KML or Cursor-on-Target");
  add_project_arguments(cmd, o.file, o.session, front, "The project file (*.gpkg)", "Only this session");
  if (front == Front::shell)
  {
    cmd.add_option("FORMAT", o.format_word, "The format, as --format gives it")->type_name("csv|geojson|kml|cot");
    cmd.add_option("OUT", o.out_word, "The file to write, as --output gives it")->type_name("OUT");
  }
  CLI::Option* format = cmd.add_option("--format", o.format, "csv, geojson, kml or cot")->type_name("F");
  CLI::Option* out = cmd.add_option("-o,--output", o.out, "The file to write")->type_name("OUT");
  cmd.add_flag("--shots", o.shots, "Every shot instead of one feature per named target (its estimate)");
  cmd.add_flag("--raw-csv", o.raw_csv,
    "CSV: write names as stored, even one a spreadsheet would take for a formula (=, +, -, @, tab or CR "
    "first; by default such a name gets a leading ')");
  add_crs_options(cmd, o.crs);
  if (front == Front::subcommand)
  {
    format->required();
    out->required();
  }
}

void run_export(const storage::Project& project, const std::optional<std::string>& session, const ExportOptions& o)
{
  const std::string format_name = positional_or_option(o.format_word, o.format, "--format");
  const std::string out = positional_or_option(o.out_word, o.out, "--output");
  if (format_name.empty() || out.empty())
  {
    throw UsageError("export needs a format and a file (expected 'export FORMAT OUT' or 'export --format F -o OUT')");
  }
  const auto format = storage::export_format(format_name);
  if (!format)
  {
    throw UsageError(fmt::format("--format: '{}' is not a format (expected csv, geojson, kml or cot)", format_name));
  }
  // The CSV's x, y, z: --crs, else the project's CRS, else each session's UTM zone (with_session_crs); the
  // other formats are WGS84 by their definitions.
  const bool csv = *format == storage::ExportFormat::csv;
  const CrsOutput crs(csv ? with_project_crs(o.crs, project) : o.crs);
  if (crs.crs() != nullptr && !csv)
  {
    throw UsageError(fmt::format("--crs is for the CSV export (its x, y, z columns); {} stays in WGS84{}", format_name,
      *format == storage::ExportFormat::kml || *format == storage::ExportFormat::geojson
        ? " with heights above the geoid (--geoid)"
        : ""));
  }
  storage::ExportPositions positions{crs.crs(), &crs.geoid(), {}};
  std::map<std::string, std::unique_ptr<CrsOutput>> zones; // one per code: sessions in one zone share it
  if (csv && crs.crs() == nullptr)
  {
    for (const storage::SessionInfo& s : project.sessions())
    {
      if (!session || s.name == *session)
      {
        const CrsOptions zone = with_session_crs(o.crs, project, s);
        std::unique_ptr<CrsOutput>& c = zones[zone.crs];
        if (!c)
        {
          c = std::make_unique<CrsOutput>(zone);
        }
        positions.session_crs.emplace(s.name, c->crs());
      }
    }
  }
  const ExportCounts n = export_project(project, session, *format, out, o.shots,
    o.raw_csv ? storage::CsvCells::raw : storage::CsvCells::neutralised, positions);
  std::cout << fmt::format("wrote {} {}{} to {} ({})\n", n.targets, o.shots ? "shots" : "targets",
    n.tracks_written ? fmt::format(" and {} track{}", n.tracks, n.tracks == 1 ? "" : "s") : std::string(), out,
    format_name);
}

} // namespace tnav::ops
