// tnav new: an empty project file.

#include "cli.hpp"

#include <tnav/ops/crs_output.hpp>
#include <tnav/storage/project.hpp>

#include <fmt/format.h>

#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct NewOptions
{
  std::string file;
  std::string name;
  std::string crs;
  bool strict = false;
};

void run_new(const NewOptions& o)
{
  std::optional<storage::ProjectCrs> crs;
  if (!o.crs.empty())
  {
    crs = ops::project_crs_record(o.crs, o.strict, "--crs");
  }
  const storage::Project project = storage::Project::create(o.file, {.name = o.name}, crs);
  std::cout << fmt::format("created {} (GeoPackage 1.3, tnav project schema {}){}\n", o.file, project.schema_version(),
    crs ? fmt::format(", project CRS {} ({})", crs->code, crs->name) : std::string());
}

} // namespace

void add_new(CLI::App& app)
{
  auto opts = std::make_shared<NewOptions>();
  CLI::App* cmd = app.add_subcommand("new", "Create an empty project file (a GeoPackage)");
  cmd->add_option("FILE", opts->file, "The project file to create (*.gpkg); it must not exist")->required();
  cmd->add_option("--name", opts->name, "A title for the project")->type_name("S");
  cmd->add_option("--crs", opts->crs,
       "The project's coordinate reference system (any PROJ string: EPSG:32652+5773): the default --crs of its "
       "commands, recorded in gpkg_spatial_ref_sys (the layers stay EPSG:4979); 'tnav crs' changes it")
    ->type_name("CODE");
  cmd->add_flag("--strict-crs", opts->strict,
    "Refuse a CRS that PROJ can reach from WGS84 only by an inexact (ballpark) transformation, instead of warning");
  cmd->callback([opts] { run_new(*opts); });
}

} // namespace tnav::app
