// tnav locate: the target of one observation.

#include "cli.hpp"

#include <tnav/ops/crs_output.hpp>
#include <tnav/storage/project.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/grid.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/uncertainty.hpp>

#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <memory>

namespace tnav::app
{
namespace
{

struct LocateOptions
{
  std::string observer;
  std::string heading;
  std::string pitch;
  std::string zenith;
  std::string range;
  bool json = false;
  ops::SensorOptions sensor;
  ops::CrsOptions crs;
  std::string project;
};

Observation observation_from(const LocateOptions& o)
{
  Observation obs;
  obs.observer = position_option(o.observer, "--observer");
  obs.attitude.heading = angle_option(o.heading, "--heading");
  if (!o.zenith.empty())
  {
    // The zenith distance is measured from straight up: the vertical angle is its complement.
    const double zenith = angle_option(o.zenith, "--zenith");
    if (!(zenith >= 0 && zenith <= 180))
    {
      throw UsageError(
        fmt::format("--zenith: '{}' is out of range (expected a zenith distance in [0, 180] degrees, 90 level)", o.zenith));
    }
    obs.attitude.pitch = 90 - zenith;
  }
  else
  {
    obs.attitude.pitch = angle_option(o.pitch, "--pitch");
  }
  obs.range = length_option(o.range, "--range");
  if (!(obs.attitude.pitch >= -90 && obs.attitude.pitch <= 90))
  {
    throw UsageError(
      fmt::format("--pitch: '{}' is out of range (expected degrees in [-90, 90])", o.pitch));
  }
  if (!(obs.range > 0))
  {
    throw UsageError(
      fmt::format("--range: '{}' is out of range (expected a distance in metres > 0)", o.range));
  }
  // The bounds every input meets (validate.hpp), named by the option that gave the value.
  try
  {
    obs.time = 0; // no time is given: 1970, inside the bounds
    validate_observation(obs);
  }
  catch (const ParseError& e)
  {
    const std::string what = e.what();
    const std::string field = what.substr(0, what.find(':'));
    throw UsageError("--" + (field == "lat" || field == "lon" || field == "h" ? std::string("observer ") + field : field) +
                     what.substr(field.size()));
  }
  return obs;
}

void run_locate(const LocateOptions& o)
{
  const Observation obs = observation_from(o);
  const TargetFix fix = locate(obs);
  const GridReference grid = grid_reference(fix.geodetic);
  const SensorModel model = ops::sensor_model_from(o.sensor);
  const Covariance3 covariance = target_covariance(obs, model);
  const Accuracy acc = accuracy(covariance);
  const ops::CrsOutput crs(o.project.empty()
      ? o.crs
      : ops::with_project_crs(o.crs, storage::Project::open(o.project, storage::OpenMode::read_only)));

  if (o.json)
  {
    nlohmann::ordered_json j({
      {"lat", fix.geodetic.lat},
      {"lon", fix.geodetic.lon},
      {"h", fix.geodetic.h},
      {"ecef", ops::json_array(fix.ecef)},
      {"enu", ops::json_array(fix.enu)},
      {"utm",
        {{"zone", grid.zone_name()}, {"easting", grid.easting}, {"northing", grid.northing},
          {"convergence_deg", grid.convergence}, {"scale", grid.scale}}},
      {"mgrs", grid.mgrs},
      {"uncertainty", [&] {
         auto u = ops::to_json(covariance, acc);
         u["sensor_model"] = ops::to_json(model);
         return u;
       }()},
    });
    crs.add_json(j, fix.geodetic);
    ops::print_json(j);
    return;
  }
  ops::Table table("target (WGS84, ellipsoidal height)");
  table
    .row("lat", ops::degrees(fix.geodetic.lat))
    .row("lon", ops::degrees(fix.geodetic.lon))
    .row("h", ops::metres(fix.geodetic.h))
    .row("ECEF x y z", ops::metres3(fix.ecef))
    .row("ENU from observer", ops::metres3(fix.enu))
    .row("UTM/UPS", fmt::format("{} E {:.3f} N {:.3f} m", grid.zone_name(), grid.easting, grid.northing))
    .row("MGRS", grid.mgrs);
  crs.add_rows(table, fix.geodetic);
  table.row("1-sigma E N U", ops::metres3(covariance.diagonal().cwiseSqrt()))
    .row("CEP50 / CE90", fmt::format("{:.3f} / {:.3f} m (horizontal)", acc.cep50, acc.ce90))
    .row("LE90", fmt::format("{:.3f} m (vertical)", acc.le90))
    .row("SEP50 / SEP90", fmt::format("{:.3f} / {:.3f} m", acc.sep50, acc.sep90))
    .row("sensor model", o.sensor.base == "paper" ? "the paper's (see --help), with the options given" : "from the options given")
    .print();
}

} // namespace

void add_locate(CLI::App& app)
{
  auto opts = std::make_shared<LocateOptions>();
  CLI::App* cmd = app.add_subcommand("locate",
    "Position a target from the observer's fix, the boresight's heading and pitch, and the laser range");
  cmd->add_option("--observer", opts->observer,
       "Observer position (degrees, degrees, metres above the WGS84 ellipsoid; also 45:30:12.5N,126:15E,656ft)")
    ->type_name("LAT,LON,H")
    ->required();
  cmd->add_option("--heading", opts->heading,
       "Boresight azimuth, clockwise from true north (degrees; also 30:15:00 or 538mil, 6400 mil to the circle)")
    ->type_name("DEG")
    ->required();
  CLI::Option* pitch = cmd->add_option("--pitch", opts->pitch,
    "The laser's vertical angle: the boresight's elevation above the local horizontal, positive up (degrees, "
    "[-90, 90]; also DMS or mils)")
    ->type_name("DEG");
  CLI::Option* zenith = cmd->add_option("--zenith", opts->zenith,
    "Instead of --pitch: the laser's zenith distance, from straight up (degrees, [0, 180], 90 level; pitch = 90 - "
    "zenith)")
    ->type_name("DEG");
  pitch->excludes(zenith);
  cmd->add_option("--range", opts->range, "Laser slant range (metres, > 0; also 3280ft, 3280usft)")
    ->type_name("M")
    ->required();
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: lat, lon, h, ecef, enu, utm, mgrs, uncertainty (with --crs or --geoid also crs and geoid)");
  ops::add_sensor_options(*cmd, opts->sensor);
  ops::add_crs_options(*cmd, opts->crs);
  ops::add_display_options(*cmd);
  cmd->add_option("--project", opts->project,
       "A project file whose CRS (tnav new --crs, tnav crs) is the default of --crs")
    ->type_name("FILE.gpkg");
  cmd->callback([opts] {
    if (opts->pitch.empty() && opts->zenith.empty())
    {
      throw UsageError("--pitch is required (or --zenith, the zenith distance)");
    }
    run_locate(*opts);
  });
}

} // namespace tnav::app
