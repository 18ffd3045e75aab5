#pragma once
/// @file
/// The correction of the observer's systematic errors found against known reference points, and
/// how it is applied to a raw observation. Raw observations are never altered: a corrected copy is
/// made for positioning.

#include <tnav/core/types.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace tnav
{

/// The heading and pitch bias at one time of a session, with their 1-sigma (a tracked calibration's
/// epoch, calibrate.hpp `track_bias`).
struct BiasEstimate
{
  double time = 0; ///< seconds since the epoch (UTC), as Observation::time
  double heading_bias_deg = 0;
  double pitch_bias_deg = 0;
  double heading_sigma_deg = 0;
  double pitch_sigma_deg = 0;
};

/// The estimate at `time`: every field linearly interpolated between the two epochs around it,
/// held at the first before it and at the last after it. `track` must be in time order and not
/// empty.
[[nodiscard]] BiasEstimate bias_estimate_at(std::span<const BiasEstimate> track, double time);

/// One observer set-up's own calibration (`calibrate --per-station`): the corrections found from
/// the reference sightings of that set-up alone, in place of the session's for its shots.
struct StationCalibration
{
  std::int64_t station = 0; ///< the set-up (storage's stations: 1, 2, ... within a session)
  double heading_bias = 0;  ///< degrees, measured - true
  double pitch_bias = 0;    ///< degrees, measured - true
  double range_scale = 1;   ///< measured / true
  Vector3 observer_offset_enu = Vector3::Zero(); ///< true observer = measured observer + this
  /// The 1-sigma of each estimated parameter, by its name in a CalibrationResult
  /// (`heading_bias_deg`, `pitch_bias_deg`, `range_scale`, `offset_east_m`, ...): the station's
  /// calibrated model (calibrate.hpp `calibrated_model`).
  std::vector<std::pair<std::string, double>> sigmas;
};

/// Systematic errors of one observer set-up. Biases are measured minus true, so the corrected
/// value is measured minus bias; the range scale is measured / true; the observer offset is the
/// correction to add to the measured observer position (east, north, up at the observer, metres).
struct Calibration
{
  double heading_bias = 0; ///< degrees, measured - true
  double pitch_bias = 0;   ///< degrees, measured - true
  double range_scale = 1;  ///< measured / true
  Vector3 observer_offset_enu = Vector3::Zero(); ///< true observer = measured observer + this (metres, ENU)
  /// A time-varying attitude error (`calibrate --method track`): the bias epochs in time order.
  /// When not empty, a shot's heading and pitch bias are those of `bias_estimate_at` its time
  /// (`at`), and `heading_bias` and `pitch_bias` are only the session's mean, for reports.
  std::vector<BiasEstimate> track;
  /// Set-ups calibrated on their own (`calibrate --per-station`), in station order: a shot from
  /// one of them is corrected by its values instead of these (`for_station`). Empty for a tracked
  /// calibration.
  std::vector<StationCalibration> stations;

  /// The constant calibration that holds at `time`: this one without its track, with the
  /// track's heading and pitch bias at `time` when it has one.
  [[nodiscard]] Calibration at(double time) const;

  /// The calibration that holds for a shot from `station`: that set-up's own when it has one
  /// (`stations`), else this one; without `stations` either way.
  [[nodiscard]] Calibration for_station(std::int64_t station) const;

  /// The set-up's own calibration, or none.
  [[nodiscard]] const StationCalibration* station_calibration(std::int64_t station) const;

  /// True when the calibration changes nothing.
  [[nodiscard]] bool is_identity() const
  {
    return heading_bias == 0 && pitch_bias == 0 && range_scale == 1 && observer_offset_enu.isZero(0) && track.empty() &&
           stations.empty();
  }
};

/// The observation with the calibration's corrections (`calibration.at(raw.time)`) applied: heading - heading_bias,
/// pitch - pitch_bias (clamped to [-90, 90]), range / range_scale, observer moved by the offset.
/// A calibration with set-ups of its own (`stations`) needs the shot's station: the overload below.
[[nodiscard]] Observation apply(const Calibration& calibration, const Observation& raw);

/// `apply(calibration.for_station(station), raw)`: the observation of a shot from `station`.
[[nodiscard]] Observation apply(const Calibration& calibration, const Observation& raw, std::int64_t station);

} // namespace tnav
