#include <tnav/core/calibration.hpp>

#include <tnav/core/geodesy.hpp>

#include <algorithm>

namespace tnav
{

Observation apply(const Calibration& calibration, const Observation& raw)
{
  Observation corrected = raw;
  corrected.attitude.heading = raw.attitude.heading - calibration.heading_bias;
  corrected.attitude.pitch = std::clamp(raw.attitude.pitch - calibration.pitch_bias, -90.0, 90.0);
  corrected.range = raw.range / calibration.range_scale;
  if (!calibration.observer_offset_enu.isZero(0))
  {
    corrected.observer = LocalFrame(raw.observer).geodetic(calibration.observer_offset_enu);
  }
  return corrected;
}

} // namespace tnav
