#include <tnav/core/positioning.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/parse.hpp>

#include <GeographicLib/Math.hpp>

#include <cmath>

namespace tnav
{

Vector3 line_of_sight_enu(const Attitude& attitude, double range)
{
  double sin_h = 0;
  double cos_h = 0;
  double sin_p = 0;
  double cos_p = 0;
  // Degree-exact: heading 90 gives exactly east, pitch 90 exactly up.
  GeographicLib::Math::sincosd(attitude.heading, sin_h, cos_h);
  GeographicLib::Math::sincosd(attitude.pitch, sin_p, cos_p);
  return range * Vector3(cos_p * sin_h, cos_p * cos_h, sin_p);
}

void validate(const Observation& observation)
{
  check_range(observation.observer.lat, -90, 90, true, "lat", "degrees in [-90, 90]");
  check_range(observation.observer.lon, -180, 360, false, "lon", "degrees in [-180, 360)");
  check_finite(observation.observer.h, "h", "a finite height in metres");
  check_finite(observation.attitude.heading, "heading", "finite degrees");
  check_range(observation.attitude.pitch, -90, 90, true, "pitch", "degrees in [-90, 90]");
  check_finite(observation.attitude.roll, "roll", "finite degrees");
  check_positive(observation.range, "range", "a finite distance in metres > 0");
}

TargetFix locate(const Observation& observation)
{
  const LocalFrame frame(observation.observer);
  TargetFix fix;
  fix.enu = line_of_sight_enu(observation.attitude, observation.range);
  fix.ecef = frame.ecef_from_enu(fix.enu);
  fix.geodetic = to_geodetic(fix.ecef);
  return fix;
}

// The batch path, locate(span, span, BatchOptions), is in batch.cpp.

} // namespace tnav
