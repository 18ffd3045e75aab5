#include <tnav/core/calibration.hpp>

#include <tnav/core/geodesy.hpp>

#include <algorithm>

namespace tnav
{

BiasEstimate bias_estimate_at(std::span<const BiasEstimate> track, double time)
{
  const auto after = std::lower_bound(
    track.begin(), track.end(), time, [](const BiasEstimate& e, double t) { return e.time < t; });
  if (after == track.begin() || after == track.end())
  {
    BiasEstimate e = after == track.begin() ? track.front() : track.back();
    e.time = time;
    return e;
  }
  const BiasEstimate& b = *after;
  const BiasEstimate& a = *(after - 1);
  const double f = b.time > a.time ? (time - a.time) / (b.time - a.time) : 1.0;
  const auto mix = [f](double x, double y) { return x + f * (y - x); };
  return {time, mix(a.heading_bias_deg, b.heading_bias_deg), mix(a.pitch_bias_deg, b.pitch_bias_deg),
    mix(a.heading_sigma_deg, b.heading_sigma_deg), mix(a.pitch_sigma_deg, b.pitch_sigma_deg)};
}

Calibration Calibration::at(double time) const
{
  Calibration c;
  c.heading_bias = heading_bias;
  c.pitch_bias = pitch_bias;
  c.range_scale = range_scale;
  c.observer_offset_enu = observer_offset_enu;
  if (!track.empty())
  {
    const BiasEstimate e = bias_estimate_at(track, time);
    c.heading_bias = e.heading_bias_deg;
    c.pitch_bias = e.pitch_bias_deg;
  }
  return c;
}

const StationCalibration* Calibration::station_calibration(std::int64_t station) const
{
  const auto it = std::ranges::find(stations, station, &StationCalibration::station);
  return it == stations.end() ? nullptr : &*it;
}

Calibration Calibration::for_station(std::int64_t station) const
{
  Calibration c;
  if (const StationCalibration* own = station_calibration(station))
  {
    c.heading_bias = own->heading_bias;
    c.pitch_bias = own->pitch_bias;
    c.range_scale = own->range_scale;
    c.observer_offset_enu = own->observer_offset_enu;
    return c;
  }
  c.heading_bias = heading_bias;
  c.pitch_bias = pitch_bias;
  c.range_scale = range_scale;
  c.observer_offset_enu = observer_offset_enu;
  c.track = track;
  return c;
}

Observation apply(const Calibration& calibration, const Observation& raw, std::int64_t station)
{
  return calibration.stations.empty() ? apply(calibration, raw) : apply(calibration.for_station(station), raw);
}

Observation apply(const Calibration& tracked, const Observation& raw)
{
  const Calibration calibration = tracked.track.empty() ? tracked : tracked.at(raw.time);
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
