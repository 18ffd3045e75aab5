// tnav export: the targets (and the tracks of moving targets) as CSV, GeoJSON, KML or Cursor-on-Target.

#include "cli.hpp"

#include <tnav/ops/project_io.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/track.hpp>
#include <tnav/storage/export.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

// The tracks of the exported sessions, as the storage library's export takes them: the smoothed
// estimate at every shot (what `tnav targets --track NAME` lists), calibrated as the targets are.
std::vector<storage::TrackRow> export_tracks(const storage::Project& project, const std::optional<std::string>& only)
{
  std::vector<storage::TrackRow> out;
  for (const storage::SessionInfo& s : project.sessions())
  {
    if (only && s.name != *only)
    {
      continue;
    }
    for (const ops::NamedTrack& t : ops::session_tracks(project, s, false))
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

struct ExportOptions
{
  std::string file;
  std::string format;
  std::string out;
  std::string session;
};

void run_export(const ExportOptions& o)
{
  const auto format = storage::export_format(o.format);
  if (!format)
  {
    throw UsageError(fmt::format("--format: '{}' is not a format (expected csv, geojson, kml or cot)", o.format));
  }
  const storage::Project project = ops::open_project(o.file, false);
  const std::optional<std::string> session = o.session.empty() ? std::nullopt : std::optional(o.session);
  if (session)
  {
    (void)project.session(*session); // an unknown session is an error, not an empty file
  }
  const std::vector<storage::TargetRow> targets = project.targets(session);
  const std::vector<storage::TrackRow> tracks = export_tracks(project, session);
  // Written beside the output, then renamed: a failed export leaves no half-written file.
  const std::filesystem::path out(o.out);
  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream stream(tmp, std::ios::binary | std::ios::trunc);
    if (!stream)
    {
      throw Error(fmt::format("{}: cannot open the file for writing", o.out));
    }
    storage::write(stream, *format, targets, tracks);
    stream.flush();
    if (!stream)
    {
      stream.close();
      std::filesystem::remove(tmp);
      throw Error(fmt::format("{}: writing failed (disk full?)", o.out));
    }
  }
  std::filesystem::rename(tmp, out);
  const bool carried = *format != storage::ExportFormat::cot && !tracks.empty();
  std::cout << fmt::format("wrote {} targets{} to {} ({})\n", targets.size(),
    carried ? fmt::format(" and {} track{}", tracks.size(), tracks.size() == 1 ? "" : "s") : std::string(), o.out,
    o.format);
}

} // namespace

void add_export(CLI::App& app)
{
  auto opts = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "Export the targets and tracks as CSV, GeoJSON (RFC 7946), KML or Cursor-on-Target");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_option("--format", opts->format, "csv, geojson, kml or cot")->type_name("F")->required();
  cmd->add_option("-o,--output", opts->out, "The file to write")->type_name("OUT")->required();
  cmd->add_option("--session", opts->session, "Only this session")->type_name("S");
  cmd->callback([opts] { run_export(*opts); });
}

} // namespace tnav::app
