#include <tnav/core/geodesy.hpp>

#include <GeographicLib/Geocentric.hpp>

#include <GeographicLib/Math.hpp>

namespace tnav
{
namespace
{

const GeographicLib::Geocentric& wgs84()
{
  return GeographicLib::Geocentric::WGS84();
}

// The columns are the unit east, north and up vectors (up along the ellipsoid normal), as
// GeographicLib's Geocentric::Forward(..., M) gives them; built here from degree-exact sines so
// that the hot path does not allocate the std::vector that the public GeographicLib call needs.
// tests/core/geodesy_test.cpp checks it against GeographicLib.
Matrix3 rotation_at(double lat, double lon)
{
  double sin_lat = 0;
  double cos_lat = 0;
  double sin_lon = 0;
  double cos_lon = 0;
  GeographicLib::Math::sincosd(lat, sin_lat, cos_lat);
  GeographicLib::Math::sincosd(lon, sin_lon, cos_lon);
  Matrix3 r;
  r << -sin_lon, -sin_lat * cos_lon, cos_lat * cos_lon, //
    cos_lon, -sin_lat * sin_lon, cos_lat * sin_lon,     //
    0, cos_lat, sin_lat;
  return r;
}

} // namespace

Vector3 to_ecef(const Geodetic& geodetic)
{
  Vector3 ecef;
  wgs84().Forward(geodetic.lat, geodetic.lon, geodetic.h, ecef.x(), ecef.y(), ecef.z());
  return ecef;
}

Geodetic to_geodetic(const Vector3& ecef)
{
  Geodetic g;
  wgs84().Reverse(ecef.x(), ecef.y(), ecef.z(), g.lat, g.lon, g.h);
  return g;
}

Matrix3 enu_to_ecef_rotation(const Geodetic& origin)
{
  return rotation_at(origin.lat, origin.lon);
}

LocalFrame::LocalFrame(const Geodetic& origin)
  : origin_(origin)
  , origin_ecef_(to_ecef(origin))
  , rotation_(rotation_at(origin.lat, origin.lon))
{
}

Vector3 LocalFrame::enu(const Geodetic& point) const
{
  return enu_from_ecef(to_ecef(point));
}

Vector3 LocalFrame::enu_from_ecef(const Vector3& ecef) const
{
  return rotation_.transpose() * (ecef - origin_ecef_);
}

Vector3 LocalFrame::ecef_from_enu(const Vector3& enu) const
{
  return origin_ecef_ + rotation_ * enu;
}

Geodetic LocalFrame::geodetic(const Vector3& enu) const
{
  return to_geodetic(ecef_from_enu(enu));
}

} // namespace tnav
