#include <tnav/ops/operations.hpp>

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>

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

} // namespace tnav::ops
