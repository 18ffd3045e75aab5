// tnav inverse: what separates two points.

#include "cli.hpp"

#include <tnav/ops/crs_output.hpp>
#include <tnav/storage/project.hpp>
#include <tnav/ops/output.hpp>

#include <tnav/core/inverse.hpp>

#include <fmt/format.h>

#include <memory>

namespace tnav::app
{
namespace
{

struct InverseOptions
{
  std::string from;
  std::string to;
  bool json = false;
  ops::CrsOptions crs;
  std::string project;
};

void run_inverse(const InverseOptions& o)
{
  const Geodetic from = position_option(o.from, "--from");
  const Geodetic to = position_option(o.to, "--to");
  const Inverse inv = inverse(from, to);
  const ops::CrsOutput crs(o.project.empty()
      ? o.crs
      : ops::with_project_crs(o.crs, storage::Project::open(o.project, storage::OpenMode::read_only)));
  if (o.json)
  {
    nlohmann::ordered_json j({
      {"slant_range", inv.slant_range},
      {"horizontal_range", inv.horizontal_range},
      {"height_difference", inv.height_difference},
      {"azimuth", inv.azimuth},
      {"elevation", inv.elevation},
    });
    crs.add_json(j, from, to);
    ops::print_json(j);
    return;
  }
  ops::Table table("from -> to");
  table
    .row("slant range", ops::metres(inv.slant_range))
    .row("horizontal range", ops::metres(inv.horizontal_range) + " (geodesic on WGS84)")
    .row("height difference", ops::metres(inv.height_difference) + " (h_to - h_from)")
    .row("azimuth", ops::angle(inv.azimuth))
    .row("elevation", ops::angle(inv.elevation));
  crs.add_rows(table, from, "from ");
  crs.add_rows(table, to, "to ");
  table.print();
}

} // namespace

void add_inverse(CLI::App& app)
{
  auto opts = std::make_shared<InverseOptions>();
  CLI::App* cmd = app.add_subcommand("inverse",
    "Slant range, horizontal range, height difference, azimuth and elevation from one point to another");
  cmd->add_option("--from", opts->from, "First point (degrees, degrees, metres above the WGS84 ellipsoid; also 45:30:12.5N,126:15E,656ft)")
    ->type_name("LAT,LON,H")
    ->required();
  cmd->add_option("--to", opts->to, "Second point (as --from)")
    ->type_name("LAT,LON,H")
    ->required();
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: slant_range, horizontal_range, height_difference, azimuth, elevation (with --crs or "
    "--geoid also crs and geoid, of both points)");
  ops::add_crs_options(*cmd, opts->crs);
  ops::add_display_options(*cmd);
  cmd->add_option("--project", opts->project,
       "A project file whose CRS (tnav new --crs, tnav crs) is the default of --crs")
    ->type_name("FILE.gpkg");
  cmd->callback([opts] { run_inverse(*opts); });
}

} // namespace tnav::app
