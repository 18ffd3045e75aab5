#include <tnav/ops/calibrate.hpp>

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>

#include <iostream>
#include <vector>

namespace tnav::ops
{

SessionCalibration calibrate_session(storage::Project& project, const std::string& session, CalibrationMethod method,
  const Unknowns& unknowns, const std::optional<SensorModel>& model)
{
  const std::string file = project.file().string();
  SessionCalibration out;
  out.model = model.value_or(project.session(session).sensor_model);
  const std::vector<Sighting> sightings = project.observations(session);
  std::vector<ReferencePoint> references;
  for (const storage::StoredReference& r : project.references(session))
  {
    references.push_back(r.point);
  }
  const std::vector<ReferenceSighting> pairs = pair_references(sightings, references, file + ", session " + session);
  if (pairs.empty())
  {
    throw Error(fmt::format("{}: session '{}' has no sightings of a reference point (expected shots of kind "
                            "'reference' of its reference points to calibrate with)",
      file, session));
  }
  out.result = calibrate(pairs, method, unknowns, out.model);
  nlohmann::ordered_json report = to_json(out.result);
  report["sensor_model"] = to_json(out.model);
  // The targets' figures after it: the estimated systematic parts replaced by their uncertainty.
  out.calibrated = calibrated_model(out.model, out.result);
  report["calibrated_sensor_model"] = to_json(out.calibrated);
  out.id = project.store_calibration(session, std::string(to_string(out.result.method)), out.result.calibration,
    out.result.residual_rms_m, report.dump(), out.calibrated);
  return out;
}

nlohmann::ordered_json calibration_json(const SessionCalibration& c, const std::string& session)
{
  nlohmann::ordered_json j = to_json(c.result);
  j["calibration_id"] = c.id;
  j["session"] = session;
  return j;
}

void define_calibrate(CLI::App& cmd, CalibrateOptions& o, Front front)
{
  cmd.description("Estimate the unit's heading and pitch bias (and range scale, observer offset) from sightings of "
                  "known reference points");
  if (front == Front::subcommand)
  {
    cmd.add_option("source", o.source,
         "A project file (stores the calibration and recomputes the session's targets), or an observation CSV with "
         "rows of kind 'reference' (prints the calibration only)")
      ->type_name("FILE.gpkg|OBS.csv")
      ->required();
    cmd.add_option("--session", o.session, "The session to calibrate (project file; default: the only one)")
      ->type_name("S");
    cmd.add_option("--references", o.references,
         "Known reference points, with an observation CSV: name,lat,lon,h[,sigma]")
      ->type_name("REF.csv");
  }
  else
  {
    cmd.add_option("METHOD", o.method_word, "The method, as --method gives it")->type_name("paper|exact|full");
  }
  cmd.add_option("--method", o.method,
       "paper: the paper's eq. 38 (heading, pitch); exact: closed form per sighting, averaged (heading, pitch, "
       "scale); full: weighted Gauss-Newton with blunder detection (default)")
    ->type_name("paper|exact|full");
  cmd.add_option("--estimate", o.estimate,
       "Unknowns beyond heading and pitch, with --method full: scale, offset (east, north), offset-up")
    ->type_name("LIST");
  cmd.add_flag("--json", o.json,
    "Print one JSON object: method, heading_bias_deg, pitch_bias_deg, range_scale, observer_offset_enu_m, "
    "residual_rms_m, and the covariance, test and residuals");
  add_sensor_options(cmd, o.sensor);
}

CalibrationMethod calibration_method(const CalibrateOptions& o)
{
  const std::string method = positional_or_option(o.method_word, o.method, "--method");
  try
  {
    return parse_calibration_method(method.empty() ? "full" : method, "--method");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

Unknowns calibration_unknowns(const CalibrateOptions& o)
{
  try
  {
    return Unknowns::parse(o.estimate, "--estimate");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

void run_calibrate(storage::Project& project, const std::string& session, const CalibrateOptions& o)
{
  const CalibrationMethod method = calibration_method(o);
  const Unknowns unknowns = calibration_unknowns(o);
  // The session's own model (imported with it), unless the options give another.
  const std::optional<SensorModel> model =
    given(o.sensor) ? std::optional(sensor_model_from(o.sensor)) : std::nullopt;
  const SessionCalibration c = calibrate_session(project, session, method, unknowns, model);
  if (o.json)
  {
    print_json(calibration_json(c, session));
    return;
  }
  print_report(c.result);
  std::cout << fmt::format("\nstored as calibration {} of session '{}' in {}; its targets were recomputed from "
                           "the raw observations\n",
    c.id, session, project.file().string());
}

} // namespace tnav::ops
