// Geodesy against GeographicLib: ECEF <-> geodetic <-> ENU round trips near the poles, across the
// antimeridian, and for heights from -100 m to 10 km.

#include <tnav/core/geodesy.hpp>

#include <Eigen/LU>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace
{

using tnav::Geodetic;
using tnav::Vector3;

// 1e-9 m is far below a laser's millimetre; GeographicLib's own round trip is ~1e-9 m at 6e6 m.
constexpr double kMetres = 2e-8;
constexpr double kDegrees = 1e-12;

std::vector<Geodetic> sample_points()
{
  std::vector<Geodetic> points;
  for (double lat : {-90.0, -89.9999, -60.0, -45.0, -0.5, 0.0, 12.3, 45.0, 89.99999, 90.0})
  {
    for (double lon : {-180.0, -179.9999, -90.0, 0.0, 126.0, 179.9999})
    {
      for (double h : {-100.0, 0.0, 234.5, 10000.0})
      {
        points.push_back({lat, lon, h});
      }
    }
  }
  return points;
}

TEST(Geodesy, EcefMatchesGeographicLib)
{
  const auto& wgs84 = GeographicLib::Geocentric::WGS84();
  for (const Geodetic& p : sample_points())
  {
    double x = 0;
    double y = 0;
    double z = 0;
    wgs84.Forward(p.lat, p.lon, p.h, x, y, z);
    const Vector3 ecef = tnav::to_ecef(p);
    EXPECT_NEAR(ecef.x(), x, kMetres);
    EXPECT_NEAR(ecef.y(), y, kMetres);
    EXPECT_NEAR(ecef.z(), z, kMetres);
  }
}

TEST(Geodesy, GeodeticRoundTrip)
{
  for (const Geodetic& p : sample_points())
  {
    const Geodetic back = tnav::to_geodetic(tnav::to_ecef(p));
    EXPECT_NEAR(back.lat, p.lat, kDegrees) << p.lat << ' ' << p.lon << ' ' << p.h;
    EXPECT_NEAR(back.h, p.h, kMetres);
    if (std::abs(p.lat) < 90) // longitude is arbitrary at the poles
    {
      EXPECT_NEAR(std::remainder(back.lon - p.lon, 360.0), 0.0, kDegrees);
      EXPECT_GE(back.lon, -180.0);
      EXPECT_LT(back.lon, 180.0);
    }
  }
}

TEST(Geodesy, EquatorHandWorked)
{
  // On the equator at longitude 0, ECEF is (a + h, 0, 0); at the pole (0, 0, b + h).
  constexpr double a = 6378137.0;
  constexpr double f = 1 / 298.257223563;
  const Vector3 equator = tnav::to_ecef({0, 0, 100});
  EXPECT_NEAR(equator.x(), a + 100, 1e-9);
  EXPECT_NEAR(equator.y(), 0, 1e-9);
  EXPECT_NEAR(equator.z(), 0, 1e-9);
  const Vector3 pole = tnav::to_ecef({90, 0, -100});
  EXPECT_NEAR(pole.x(), 0, 1e-9);
  EXPECT_NEAR(pole.z(), a * (1 - f) - 100, 1e-8);
}

TEST(Geodesy, RotationMatchesGeographicLib)
{
  const auto& wgs84 = GeographicLib::Geocentric::WGS84();
  for (const Geodetic& p : sample_points())
  {
    std::vector<double> m(9);
    double x = 0;
    double y = 0;
    double z = 0;
    wgs84.Forward(p.lat, p.lon, p.h, x, y, z, m);
    const tnav::Matrix3 r = tnav::enu_to_ecef_rotation(p);
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
      {
        EXPECT_NEAR(r(i, j), m[static_cast<std::size_t>(3 * i + j)], 1e-15);
      }
    }
    EXPECT_TRUE((r.transpose() * r).isIdentity(1e-15));
    EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
  }
}

TEST(LocalFrame, MatchesLocalCartesian)
{
  // Points 1.5 km away in every direction, including across the antimeridian and over the pole.
  for (const Geodetic& origin : sample_points())
  {
    const tnav::LocalFrame frame(origin);
    const GeographicLib::LocalCartesian reference(origin.lat, origin.lon, origin.h);
    for (const Vector3& enu : {Vector3(1500, 0, 0), Vector3(-1500, 20, 3), Vector3(10, 1500, -40),
           Vector3(0, -1500, 100), Vector3(0, 0, 5000)})
    {
      double lat = 0;
      double lon = 0;
      double h = 0;
      reference.Reverse(enu.x(), enu.y(), enu.z(), lat, lon, h);
      const Geodetic g = frame.geodetic(enu);
      EXPECT_NEAR(g.lat, lat, kDegrees);
      EXPECT_NEAR(g.h, h, kMetres);
      if (std::abs(lat) < 89.9999)
      {
        EXPECT_NEAR(std::remainder(g.lon - lon, 360.0), 0.0, kDegrees);
      }
      // And back to ENU.
      const Vector3 back = frame.enu(g);
      EXPECT_NEAR((back - enu).norm(), 0.0, kMetres);
    }
  }
}

TEST(LocalFrame, AcrossTheAntimeridian)
{
  // 0.001 deg either side of 180 at the equator: about 111 m east-west apart.
  const tnav::LocalFrame frame({0, 179.9995, 0});
  const Vector3 enu = frame.enu({0, -179.9995, 0});
  EXPECT_NEAR(enu.x(), 6378137.0 * 0.001 * M_PI / 180, 1e-3);
  EXPECT_NEAR(enu.y(), 0, 1e-9);
  EXPECT_LT(enu.z(), 0); // below the tangent plane
}

} // namespace
