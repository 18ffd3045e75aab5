#pragma once
/// @file
/// Turning reference sightings into a calibration and printing its report, shared by the CSV and
/// project-file forms of `tnav calibrate`.

#include <tnav/core/calibrate.hpp>
#include <tnav/core/sighting.hpp>

#include <nlohmann/json.hpp>

#include <span>
#include <string_view>
#include <vector>

namespace tnav::ops
{

/// The reference sightings among `sightings`, each paired with its known point from `references`
/// by name. Throws ParseError naming `source` and the line of a sighting whose reference point is
/// not in `references`.
[[nodiscard]] std::vector<ReferenceSighting> pair_references(
  std::span<const Sighting> sightings, std::span<const ReferencePoint> references, std::string_view source);

/// The report as JSON: the contract's keys (method, heading_bias_deg, pitch_bias_deg, range_scale,
/// observer_offset_enu_m, residual_rms_m) and the covariance, sigmas, test and residuals.
[[nodiscard]] nlohmann::ordered_json to_json(const CalibrationResult& result);

/// One set-up's own calibration as the report's `station_calibrations` lists it (storage reads
/// those back to correct each shot by its set-up's values): station, heading_bias_deg,
/// pitch_bias_deg, range_scale, observer_offset_enu_m and sigmas.
[[nodiscard]] nlohmann::ordered_json to_json(const StationCalibration& station);

/// Prints the report as a readable table.
void print_report(const CalibrationResult& result);

} // namespace tnav::ops
