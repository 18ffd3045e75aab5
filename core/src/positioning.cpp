#include <tnav/core/positioning.hpp>
#include <tnav/core/validate.hpp>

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
  validate_observation(observation); // the one check of input (validate.hpp)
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
