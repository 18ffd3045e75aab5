// Tracking a time-varying attitude error (tnav/core/calibrate.hpp, track_bias): a Kalman filter
// with a random-walk heading and pitch bias over reference sightings in time order, and a
// Rauch-Tung-Striebel smoother.

#include <tnav/core/calibrate.hpp>

#include <tnav/core/error.hpp>

#include "calibrate_geometry.hpp"

#include <GeographicLib/Math.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace tnav
{

using namespace calibrate_detail;

std::vector<BiasEstimate> track_bias(
  std::span<const ReferenceSighting> sightings, const SensorModel& model, const BiasTrackOptions& options)
{
  const std::vector<Geometry> g = geometry_of(sightings);
  const Unknowns none;
  // Two independent scalar random walks (heading, pitch), so each is its own 1-state filter.
  struct Step
  {
    double time, x_pred[2], p_pred[2], x[2], p[2];
  };
  std::vector<Step> steps(g.size());
  double x[2] = {0, 0};
  double p[2] = {options.initial_sigma_deg * options.initial_sigma_deg, options.initial_sigma_deg * options.initial_sigma_deg};
  double last_time = g.empty() ? 0 : g.front().sighting->observation.time;
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    const Observation& o = g[i].sighting->observation;
    if (o.time < last_time)
    {
      throw ParseError(fmt::format("sighting {}: reference sightings must be in time order for tracking",
        sighting_label(*g[i].sighting)));
    }
    const double dt = o.time - last_time;
    last_time = o.time;
    const Vector3& v = g[i].reference_enu;
    const double z[2] = {GeographicLib::Math::AngDiff(GeographicLib::Math::atan2d(v.x(), v.y()), o.attitude.heading),
      o.attitude.pitch - GeographicLib::Math::atan2d(v.z(), std::hypot(v.x(), v.y()))};
    // Each sighting measures the bias with the errors of the closed form: random attitude noise,
    // the reference point's error and the observer position error seen from the reference.
    const Eigen::Vector3d sig = observation_sigmas(g[i], model, none);
    const double r[2] = {std::pow(sig[0] / kDeg, 2), std::pow(sig[1] / kDeg, 2)};
    Step& s = steps[i];
    s.time = o.time;
    for (int k = 0; k < 2; ++k)
    {
      s.x_pred[k] = x[k];
      s.p_pred[k] = p[k] + options.process_noise_deg2_per_s * dt;
      const double gain = s.p_pred[k] / (s.p_pred[k] + r[k]);
      x[k] = s.x_pred[k] + gain * (z[k] - s.x_pred[k]);
      p[k] = (1 - gain) * s.p_pred[k];
      s.x[k] = x[k];
      s.p[k] = p[k];
    }
  }
  if (options.smooth)
  {
    for (std::size_t i = steps.size(); i-- > 1;)
    {
      for (int k = 0; k < 2; ++k)
      {
        Step& s = steps[i - 1];
        const Step& next = steps[i];
        const double c = s.p[k] / next.p_pred[k];
        s.x[k] += c * (next.x[k] - next.x_pred[k]);
        s.p[k] += c * c * (next.p[k] - next.p_pred[k]);
      }
    }
  }
  std::vector<BiasEstimate> out;
  out.reserve(steps.size());
  for (const Step& s : steps)
  {
    out.push_back({s.time, s.x[0], s.x[1], std::sqrt(s.p[0]), std::sqrt(s.p[1])});
  }
  return out;
}

Calibration bias_at(std::span<const BiasEstimate> track, double time)
{
  Calibration c;
  if (track.empty())
  {
    return c;
  }
  const BiasEstimate e = bias_estimate_at(track, time);
  c.heading_bias = e.heading_bias_deg;
  c.pitch_bias = e.pitch_bias_deg;
  return c;
}

} // namespace tnav
