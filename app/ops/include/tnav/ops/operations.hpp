#pragma once
/// @file
/// The operations on a project that both front-ends (the subcommands and the survey shell) run:
/// one implementation each, so that a shell command and its subcommand do and print the same.

#include <tnav/core/calibrate.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace tnav::ops
{

/// A calibration computed and stored for a session.
struct SessionCalibration
{
  CalibrationResult result;
  SensorModel model;      ///< the model it was estimated under
  SensorModel calibrated; ///< the model after it, under which the session's targets' figures are now
  std::int64_t id = 0;    ///< of the stored calibration
};

/// Calibrates `session` against its reference sightings with `method` and `unknowns`, under
/// `model` (none: the session's own, as imported), stores the calibration with its report and
/// the calibrated model, and recomputes the session's targets. Throws tnav::Error naming the file
/// and session when it has no sightings of a reference point; what `calibrate` throws when the
/// sightings cannot determine an unknown.
SessionCalibration calibrate_session(storage::Project& project, const std::string& session, CalibrationMethod method,
  const Unknowns& unknowns, const std::optional<SensorModel>& model);

/// `calibrate --json`'s object: the estimator's report with `calibration_id` and `session`.
[[nodiscard]] nlohmann::ordered_json calibration_json(const SessionCalibration& c, const std::string& session);

} // namespace tnav::ops
