// tnav crs: show or set the project's coordinate reference system.

#include "cli.hpp"

#include <tnav/ops/crs_output.hpp>
#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/storage/project.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct CrsCommandOptions
{
  std::string file;
  std::string code;
  bool unset = false;
  bool strict = false;
  bool json = false;
};

void print_crs(const std::string& file, const std::optional<storage::ProjectCrs>& crs, bool json)
{
  if (json)
  {
    if (!crs)
    {
      ops::print_json(nullptr);
      return;
    }
    ops::print_json({{"code", crs->code}, {"name", crs->name}, {"srs_id", crs->srs_id},
      {"organization", crs->identifier ? nlohmann::ordered_json(crs->identifier->first) : nlohmann::ordered_json("NONE")},
      {"organization_coordsys_id",
        crs->identifier ? crs->identifier->second : crs->srs_id}});
    return;
  }
  if (!crs)
  {
    std::cout << fmt::format("{}: no project CRS (each session is shown in the UTM zone of its origin; set one with "
                             "'tnav crs {} CODE')\n",
      file, file);
    return;
  }
  std::cout << fmt::format("{}: project CRS {} ({}), gpkg_spatial_ref_sys srs_id {}\n", file, crs->code, crs->name,
    crs->srs_id);
}

void run_crs(const CrsCommandOptions& o)
{
  if (o.unset && !o.code.empty())
  {
    throw UsageError("--unset removes the project's CRS: a CODE is not expected with it");
  }
  if (o.code.empty() && !o.unset)
  {
    const storage::Project project = storage::Project::open(o.file, storage::OpenMode::read_only);
    print_crs(o.file, project.crs(), o.json);
    return;
  }
  std::optional<storage::ProjectCrs> record;
  if (!o.unset)
  {
    record = ops::project_crs_record(o.code, o.strict, "CODE");
  }
  storage::Project project = storage::Project::open(o.file, storage::OpenMode::read_write);
  project.set_crs(record);
  print_crs(o.file, project.crs(), o.json);
}

} // namespace

void add_crs(CLI::App& app)
{
  auto opts = std::make_shared<CrsCommandOptions>();
  CLI::App* cmd = app.add_subcommand("crs",
    "Show or set the project's coordinate reference system: the default --crs of targets, measure, export (CSV), "
    "the survey shell, and locate and inverse with --project");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_option("CODE", opts->code,
       "The CRS to set (any PROJ string: EPSG:32652+5773, WKT, PROJJSON); without it the project's CRS is shown")
    ->type_name("CODE");
  cmd->add_flag("--unset", opts->unset, "Remove the project's CRS");
  cmd->add_flag("--strict-crs", opts->strict,
    "Refuse a CRS that PROJ can reach from WGS84 only by an inexact (ballpark) transformation, instead of warning");
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: code, name, srs_id, organization, organization_coordsys_id (null without a CRS)");
  cmd->callback([opts] { run_crs(*opts); });
}

} // namespace tnav::app
