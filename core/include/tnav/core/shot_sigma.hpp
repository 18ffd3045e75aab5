#pragma once
/// @file
/// The 1-sigma errors a device reported for one shot, and the sensor model that holds for the shot
/// with them.

#include <tnav/core/uncertainty.hpp>

#include <limits>

namespace tnav
{

/// The 1-sigma errors the stream reported for one shot, NaN where it said nothing: from the GST
/// nearest the shot (position) and the PASHR nearest the shot (attitude, used when the attitude
/// came from the INS).
struct ShotSigma
{
  double east = std::numeric_limits<double>::quiet_NaN();    ///< metres (GST longitude error)
  double north = std::numeric_limits<double>::quiet_NaN();   ///< metres (GST latitude error)
  double up = std::numeric_limits<double>::quiet_NaN();      ///< metres (GST altitude error)
  double heading = std::numeric_limits<double>::quiet_NaN(); ///< degrees
  double pitch = std::numeric_limits<double>::quiet_NaN();   ///< degrees
};

/// `model` with the random parts of the position and attitude replaced by what the stream reported
/// for the shot (where it reported something).
[[nodiscard]] SensorModel sensor_model_for(const ShotSigma& sigma, SensorModel model);

} // namespace tnav
