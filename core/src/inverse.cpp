#include <tnav/core/inverse.hpp>

#include <tnav/core/geodesy.hpp>

#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/Math.hpp>

#include <cmath>

namespace tnav
{

AzimuthElevation azimuth_elevation(const Vector3& enu)
{
  AzimuthElevation ae;
  ae.azimuth = GeographicLib::Math::atan2d(enu.x(), enu.y());
  if (ae.azimuth < 0)
  {
    ae.azimuth += 360;
  }
  // atan2d gives (-180, 180]; a tiny negative azimuth plus 360 can round to exactly 360.
  if (ae.azimuth >= 360)
  {
    ae.azimuth -= 360;
  }
  ae.azimuth += 0.0; // -0 -> +0
  ae.elevation = GeographicLib::Math::atan2d(enu.z(), std::hypot(enu.x(), enu.y())) + 0.0;
  return ae;
}

Inverse inverse(const Geodetic& from, const Geodetic& to)
{
  Inverse result;
  const LocalFrame frame(from);
  const Vector3 to_ecef_m = to_ecef(to);
  result.slant_range = (to_ecef_m - frame.origin_ecef()).norm();
  GeographicLib::Geodesic::WGS84().Inverse(from.lat, from.lon, to.lat, to.lon, result.horizontal_range);
  result.height_difference = to.h - from.h;
  const AzimuthElevation ae = azimuth_elevation(frame.enu_from_ecef(to_ecef_m));
  result.azimuth = ae.azimuth;
  result.elevation = ae.elevation;
  return result;
}

} // namespace tnav
