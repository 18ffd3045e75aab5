// tnav calibrate: the observer's attitude (and range, position) errors from reference sightings.

#include "cli.hpp"

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/operations.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct CalibrateOptions
{
  std::string source;
  std::string references;
  std::string session;
  std::string method = "full";
  std::string estimate;
  bool json = false;
  ops::SensorOptions sensor;
};

CalibrationMethod method_option(const std::string& value)
{
  try
  {
    return parse_calibration_method(value, "--method");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

Unknowns estimate_option(const std::string& value)
{
  try
  {
    return Unknowns::parse(value, "--estimate");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

void report(const CalibrationResult& result, bool json)
{
  if (json)
  {
    ops::print_json(ops::to_json(result));
  }
  else
  {
    ops::print_report(result);
  }
}

void run_calibrate(const CalibrateOptions& o)
{
  const CalibrationMethod method = method_option(o.method);
  const Unknowns unknowns = estimate_option(o.estimate);
  SensorModel model = ops::sensor_model_from(o.sensor);
  const std::filesystem::path source(o.source);
  if (source.extension() == ".gpkg")
  {
    if (!o.references.empty())
    {
      throw UsageError("--references goes with an observation CSV; a project's reference points come with `tnav "
                       "import FILE.gpkg OBS.csv --references REF.csv`");
    }
    storage::Project project = ops::open_project(o.source, true);
    const std::string session = ops::choose_session(project, o.session).name;
    // The session's own model (imported with it), unless the options give another.
    const ops::SessionCalibration c = ops::calibrate_session(
      project, session, method, unknowns, ops::given(o.sensor) ? std::optional(model) : std::nullopt);
    if (o.json)
    {
      ops::print_json(ops::calibration_json(c, session));
      return;
    }
    ops::print_report(c.result);
    std::cout << fmt::format("\nstored as calibration {} of session '{}' in {}; its targets were recomputed from "
                             "the raw observations\n",
      c.id, session, o.source);
    return;
  }
  if (!o.session.empty())
  {
    throw UsageError("--session goes with a project file (*.gpkg); an observation CSV is one session");
  }
  if (o.references.empty())
  {
    throw UsageError(fmt::format("--references is required with an observation CSV ({}): the known positions of "
                                 "the reference points sighted",
      o.source));
  }
  const std::vector<Sighting> sightings = read_observations_csv(source);
  const std::vector<ReferencePoint> references = read_references_csv(std::filesystem::path(o.references));
  const std::vector<ReferenceSighting> pairs = ops::pair_references(sightings, references, o.source);
  if (pairs.empty())
  {
    throw Error(fmt::format("{}: no rows of kind 'reference' (expected sightings of the points in {})", o.source,
      o.references));
  }
  report(calibrate(pairs, method, unknowns, model), o.json);
}

} // namespace

void add_calibrate(CLI::App& app)
{
  auto opts = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand("calibrate",
    "Estimate the unit's heading and pitch bias (and range scale, observer offset) from sightings of known "
    "reference points");
  cmd->add_option("source", opts->source,
       "A project file (stores the calibration and recomputes the session's targets), or an observation CSV with "
       "rows of kind 'reference' (prints the calibration only)")
    ->type_name("FILE.gpkg|OBS.csv")
    ->required();
  cmd->add_option("--session", opts->session, "The session to calibrate (project file; default: the only one)")->type_name("S");
  cmd->add_option("--references", opts->references, "Known reference points, with an observation CSV: name,lat,lon,h[,sigma]")
    ->type_name("REF.csv");
  cmd->add_option("--method", opts->method,
       "paper: the paper's eq. 38 (heading, pitch); exact: closed form per sighting, averaged (heading, pitch, "
       "scale); full: weighted Gauss-Newton with blunder detection (default)")
    ->type_name("paper|exact|full");
  cmd->add_option("--estimate", opts->estimate,
       "Unknowns beyond heading and pitch, with --method full: scale, offset (east, north), offset-up")
    ->type_name("LIST");
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: method, heading_bias_deg, pitch_bias_deg, range_scale, observer_offset_enu_m, "
    "residual_rms_m, and the covariance, test and residuals");
  ops::add_sensor_options(*cmd, opts->sensor);
  cmd->callback([opts] { run_calibrate(*opts); });
}

} // namespace tnav::app
