// tnav calibrate: the observer's attitude (and range, position) errors from reference sightings.

#include "cli.hpp"

#include <tnav/ops/crs_output.hpp>

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/calibrate.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/io/csv.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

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

void run_calibrate(const ops::CalibrateOptions& o)
{
  // The options are checked before the source is read (a usage error first).
  const CalibrationMethod method = ops::calibration_method(o);
  const Unknowns unknowns = ops::calibration_unknowns(o);
  const SensorModel model = ops::sensor_model_from(o.sensor);
  const std::filesystem::path source(o.source);
  if (source.extension() == ".gpkg")
  {
    if (!o.references.empty() || !o.references_crs.empty())
    {
      throw UsageError("--references (and --references-crs) go with an observation CSV; a project's reference points come with `tnav "
                       "import FILE.gpkg OBS.csv --references REF.csv`");
    }
    storage::Project project = ops::open_project(o.source, true);
    ops::run_calibrate(project, ops::choose_session(project, o.session).name, o);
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
  const std::vector<Sighting> sightings = ops::without_lines(read_observations_csv(source), ops::excluded_lines(o), o.source);
  const std::vector<ReferencePoint> references = ops::read_references(o.references, o.references_crs, o.strict_crs);
  const std::vector<ReferenceSighting> pairs = ops::pair_references(sightings, references, o.source);
  if (pairs.empty())
  {
    throw Error(fmt::format("{}: no rows of kind 'reference' (expected sightings of the points in {})", o.source,
      o.references));
  }
  ops::check_reference_ranges(pairs, o.source);
  report(calibrate(pairs, method, unknowns, model), o.json);
}

} // namespace

void add_calibrate(CLI::App& app)
{
  auto opts = std::make_shared<ops::CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand("calibrate");
  ops::define_calibrate(*cmd, *opts, ops::Front::subcommand);
  cmd->callback([opts] { run_calibrate(*opts); });
}

} // namespace tnav::app
