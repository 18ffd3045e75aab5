#include "calibrate_geometry.hpp"

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace tnav::calibrate_detail
{

std::vector<Geometry> geometry_of(std::span<const ReferenceSighting> sightings)
{
  std::vector<Geometry> g;
  g.reserve(sightings.size());
  for (const ReferenceSighting& s : sightings)
  {
    validate(s.observation);
    const Vector3 v = LocalFrame(s.observation.observer).enu(s.reference);
    if (v.norm() < 1e-3)
    {
      throw ParseError(fmt::format("sighting of '{}'{}: the reference point is where the observer is (expected a "
                                   "reference at a distance)",
        s.name, s.line ? fmt::format(" (line {})", s.line) : ""));
    }
    g.push_back({v, &s});
  }
  return g;
}

// 1-sigma of the heading, pitch (radians) and range (metres) observations of one sighting: the
// random sensor errors, the reference point's error and the observer position errors that are not
// estimated, seen from the reference's distance.
Eigen::Vector3d observation_sigmas(const Geometry& g, const SensorModel& m, const Unknowns& u)
{
  const Vector3& v = g.reference_enu;
  const double h = std::hypot(v.x(), v.y());
  const double s = v.norm();
  const double ref2 = g.sighting->reference_sigma * g.sighting->reference_sigma;
  const double pos_h2 = 0.5 * ((u.offset ? m.east.sigma * m.east.sigma : m.east.variance()) +
                               (u.offset ? m.north.sigma * m.north.sigma : m.north.variance()));
  const double pos_u2 = u.offset_up ? m.up.sigma * m.up.sigma : m.up.variance();
  const double range_sys2 = u.scale ? 0.0 : m.range.constant.bias * m.range.constant.bias +
                                              std::pow(m.range.proportional.bias * s, 2);
  const double range_rand2 = m.range.constant.sigma * m.range.constant.sigma + std::pow(m.range.proportional.sigma * s, 2);
  // The same resolution floor as the full model's (see build_system).
  const double floor_rad2 = std::pow(kResolutionDeg * kDeg, 2);
  const double sigma_h = std::sqrt(std::pow(m.heading.sigma * kDeg, 2) + (ref2 + pos_h2) / std::max(h * h, 1e-12) + floor_rad2);
  const double sigma_p = std::sqrt(std::pow(m.pitch.sigma * kDeg, 2) + (ref2 + pos_u2 + pos_h2 * std::pow(v.z() / s, 2)) / (s * s) + floor_rad2);
  const double sigma_d = std::sqrt(range_rand2 + range_sys2 + ref2 + pos_h2 + kResolutionM * kResolutionM);
  return {sigma_h, sigma_p, sigma_d};
}

std::string sighting_label(const ReferenceSighting& s)
{
  return s.line ? fmt::format("{} (line {})", s.name, s.line) : s.name;
}

} // namespace tnav::calibrate_detail
