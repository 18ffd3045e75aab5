#include <tnav/core/geodesy.hpp>

#include <GeographicLib/Geocentric.hpp>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Math.hpp>

#include <cmath>

namespace tnav
{
namespace
{

const GeographicLib::Geocentric& wgs84()
{
  return GeographicLib::Geocentric::WGS84();
}

// The ECEF position (eq. 13) and the ENU-to-ECEF rotation (columns east, north, up; up along the
// ellipsoid normal) of a geodetic point, from one degree-exact sine and cosine of latitude and
// longitude. This is GeographicLib's Geocentric::Forward(..., M) formula written out once here:
// the public GeographicLib call allocates a std::vector for M and takes the sines twice when the
// ECEF position is wanted too, which made the batch path slower than LocalCartesian
// (tests/bench/locate_bench.cpp). tests/core/geodesy_test.cpp checks both against GeographicLib.
struct Anchor
{
  Vector3 ecef;
  Matrix3 rotation;
};

Anchor anchor_at(const Geodetic& g)
{
  static const double a = GeographicLib::Constants::WGS84_a();
  static const double f = GeographicLib::Constants::WGS84_f();
  static const double e2 = f * (2 - f);
  double sin_lat = 0;
  double cos_lat = 0;
  double sin_lon = 0;
  double cos_lon = 0;
  GeographicLib::Math::sincosd(g.lat, sin_lat, cos_lat);
  GeographicLib::Math::sincosd(g.lon, sin_lon, cos_lon);
  const double n = a / std::sqrt(1 - e2 * sin_lat * sin_lat);
  const double r = (n + g.h) * cos_lat;
  Anchor anchor;
  anchor.ecef = Vector3(r * cos_lon, r * sin_lon, (n * (1 - e2) + g.h) * sin_lat);
  anchor.rotation << -sin_lon, -sin_lat * cos_lon, cos_lat * cos_lon, //
    cos_lon, -sin_lat * sin_lon, cos_lat * sin_lon,                  //
    0, cos_lat, sin_lat;
  return anchor;
}

} // namespace

Vector3 to_ecef(const Geodetic& geodetic)
{
  return anchor_at(geodetic).ecef;
}

Geodetic to_geodetic(const Vector3& ecef)
{
  Geodetic g;
  wgs84().Reverse(ecef.x(), ecef.y(), ecef.z(), g.lat, g.lon, g.h);
  return g;
}

Matrix3 enu_to_ecef_rotation(const Geodetic& origin)
{
  return anchor_at(origin).rotation;
}

LocalFrame::LocalFrame(const Geodetic& origin)
  : origin_(origin)
{
  const Anchor anchor = anchor_at(origin);
  origin_ecef_ = anchor.ecef;
  rotation_ = anchor.rotation;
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
