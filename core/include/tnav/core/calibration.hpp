#pragma once
/// @file
/// The correction of the observer's systematic errors found against known reference points, and
/// how it is applied to a raw observation. Raw observations are never altered: a corrected copy is
/// made for positioning.

#include <tnav/core/types.hpp>

#include <string>

namespace tnav
{

/// Systematic errors of one observer set-up. Biases are measured minus true, so the corrected
/// value is measured minus bias; the range scale is measured / true; the observer offset is the
/// correction to add to the measured observer position (east, north, up at the observer, metres).
struct Calibration
{
  double heading_bias = 0; ///< degrees, measured - true
  double pitch_bias = 0;   ///< degrees, measured - true
  double range_scale = 1;  ///< measured / true
  Vector3 observer_offset_enu = Vector3::Zero(); ///< true observer = measured observer + this (metres, ENU)

  /// True when the calibration changes nothing.
  [[nodiscard]] bool is_identity() const
  {
    return heading_bias == 0 && pitch_bias == 0 && range_scale == 1 && observer_offset_enu.isZero(0);
  }
};

/// The observation with the calibration's corrections applied: heading - heading_bias,
/// pitch - pitch_bias (clamped to [-90, 90]), range / range_scale, observer moved by the offset.
[[nodiscard]] Observation apply(const Calibration& calibration, const Observation& raw);

} // namespace tnav
