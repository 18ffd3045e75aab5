// tnav export: the targets as CSV, GeoJSON, KML or Cursor-on-Target.

#include "cli.hpp"
#include "project_io.hpp"

#include <tnav/core/error.hpp>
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
  const storage::Project project = open_project(o.file, false);
  const std::optional<std::string> session = o.session.empty() ? std::nullopt : std::optional(o.session);
  const std::vector<storage::TargetRow> targets = project.targets(session);
  // Written beside the output, then renamed: a failed export leaves no half-written file.
  const std::filesystem::path out(o.out);
  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream stream(tmp, std::ios::binary | std::ios::trunc);
    if (!stream)
    {
      throw Error(fmt::format("{}: cannot open the file for writing", o.out));
    }
    storage::write(stream, *format, targets);
    stream.flush();
    if (!stream)
    {
      stream.close();
      std::filesystem::remove(tmp);
      throw Error(fmt::format("{}: writing failed (disk full?)", o.out));
    }
  }
  std::filesystem::rename(tmp, out);
  std::cout << fmt::format("wrote {} targets to {} ({})\n", targets.size(), o.out, o.format);
}

} // namespace

void add_export(CLI::App& app)
{
  auto opts = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "Export the targets as CSV, GeoJSON (RFC 7946), KML or Cursor-on-Target");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_option("--format", opts->format, "csv, geojson, kml or cot")->type_name("F")->required();
  cmd->add_option("-o,--output", opts->out, "The file to write")->type_name("OUT")->required();
  cmd->add_option("--session", opts->session, "Only this session")->type_name("S");
  cmd->callback([opts] { run_export(*opts); });
}

} // namespace tnav::app
