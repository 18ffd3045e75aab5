// The inverse between two points: hand-worked geometry, known WGS84 constants, and invariants.

#include <tnav/core/inverse.hpp>
#include <tnav/core/positioning.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace
{

using tnav::Geodetic;

constexpr double kPi = 3.14159265358979323846;
constexpr double a = 6378137.0;

TEST(Inverse, AlongTheEquator)
{
  // One degree of longitude on the equator: the geodesic is the equator itself, a * pi / 180;
  // the chord is 2 a sin(0.5 deg) and dips below the horizon by half the angle.
  const tnav::Inverse inv = tnav::inverse({0, 10, 0}, {0, 11, 0});
  EXPECT_NEAR(inv.horizontal_range, a * kPi / 180, 1e-8);
  EXPECT_NEAR(inv.slant_range, 2 * a * std::sin(0.5 * kPi / 180), 1e-8);
  EXPECT_NEAR(inv.height_difference, 0, 0);
  EXPECT_NEAR(inv.azimuth, 90, 1e-12);
  EXPECT_NEAR(inv.elevation, -0.5, 1e-12);
}

TEST(Inverse, QuarterMeridian)
{
  // The WGS84 quarter meridian is 10 001 965.729 m.
  const tnav::Inverse inv = tnav::inverse({0, 30, 0}, {90, 30, 0});
  EXPECT_NEAR(inv.horizontal_range, 10001965.729, 1e-3);
  EXPECT_NEAR(inv.azimuth, 0, 1e-12);
}

TEST(Inverse, StraightUp)
{
  const tnav::Inverse inv = tnav::inverse({45, 126, 100}, {45, 126, 250});
  EXPECT_NEAR(inv.slant_range, 150, 1e-8);
  EXPECT_EQ(inv.horizontal_range, 0);
  EXPECT_EQ(inv.height_difference, 150);
  EXPECT_NEAR(inv.elevation, 90, 1e-9);
}

TEST(Inverse, CoincidentPoints)
{
  const tnav::Inverse inv = tnav::inverse({-33.9, 151.2, 20}, {-33.9, 151.2, 20});
  EXPECT_EQ(inv.slant_range, 0);
  EXPECT_EQ(inv.horizontal_range, 0);
  EXPECT_EQ(inv.azimuth, 0);
  EXPECT_EQ(inv.elevation, 0);
  EXPECT_FALSE(std::signbit(inv.azimuth));
}

TEST(Inverse, HeightDifferenceIsSignedAndExact)
{
  // docs/method.md section 9, eq. 16 erratum: the paper's sqrt(x^2 + y^2) / cos(lat) is N + h, and N
  // changes by about 3.4 m per km of north-south separation at 45 deg. tnav gives h2 - h1.
  const Geodetic p1{45, 126, 100};
  const Geodetic p2{45.009, 126, 100}; // about 1 km north, same height
  const tnav::Inverse inv = tnav::inverse(p1, p2);
  EXPECT_EQ(inv.height_difference, 0);
  EXPECT_EQ(tnav::inverse(p2, {45.009, 126, 90}).height_difference, -10);

  const auto paper_eq16 = [](const Geodetic& p) {
    constexpr double f = 1 / 298.257223563;
    constexpr double e2 = f * (2 - f);
    const double lat = p.lat * kPi / 180;
    const double lon = p.lon * kPi / 180;
    const double n = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
    const double x = (n + p.h) * std::cos(lat) * std::cos(lon);
    const double y = (n + p.h) * std::cos(lat) * std::sin(lon);
    return std::hypot(x, y) / std::cos(lat);
  };
  const double paper = paper_eq16(p2) - paper_eq16(p1);
  EXPECT_NEAR(paper, 3.4 * inv.horizontal_range / 1000, 0.1);
}

TEST(Inverse, InvertsLocate)
{
  // Invariant: from the observer, the located target lies at the measured range, heading and pitch.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 2000; ++i)
  {
    const tnav::Observation obs{0, {178 * u(rng) - 89, 360 * u(rng) - 180, 3000 * u(rng)},
      {360 * u(rng), 178 * u(rng) - 89, 0}, 1 + 5000 * u(rng)};
    const tnav::TargetFix fix = tnav::locate(obs);
    const tnav::Inverse inv = tnav::inverse(obs.observer, fix.geodetic);
    EXPECT_NEAR(inv.slant_range, obs.range, 1e-8);
    // The target goes through geodetic and back to ECEF: ~1e-8 m of rounding at 6.4e6 m, so angles
    // are good to about 1e-8 m / range.
    const double angle_tol = 1e-12 + 180 / kPi * 2e-8 / obs.range;
    EXPECT_NEAR(std::remainder(inv.azimuth - obs.attitude.heading, 360.0), 0, angle_tol / std::cos(obs.attitude.pitch * kPi / 180));
    EXPECT_NEAR(inv.elevation, obs.attitude.pitch, angle_tol);
    EXPECT_NEAR(inv.height_difference, fix.geodetic.h - obs.observer.h, 0);
    EXPECT_GE(inv.azimuth, 0);
    EXPECT_LT(inv.azimuth, 360);
  }
}

TEST(Inverse, HorizontalRangeOfLevelShots)
{
  // docs/method.md section 3: for survey distances between points at similar heights the geodesic
  // agrees with the distance in the local ENU plane to well under a millimetre per kilometre.
  // Only on the ellipsoid: the geodesic runs between footprints at h = 0, so from an observer at
  // height h the plane distance is longer by the factor (R + h) / R (0.3 m in 4 km at h = 500 m),
  // and a steep shot moves the target's footprint by about h_target * d / R.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 2000; ++i)
  {
    const tnav::Observation obs{0, {178 * u(rng) - 89, 360 * u(rng) - 180, 0}, {360 * u(rng), 0, 0},
      1 + 5000 * u(rng)};
    const tnav::TargetFix fix = tnav::locate(obs);
    const tnav::Inverse inv = tnav::inverse(obs.observer, fix.geodetic);
    EXPECT_NEAR(inv.horizontal_range, std::hypot(fix.enu.x(), fix.enu.y()), 1e-3 * obs.range / 1000);
  }
}

TEST(Inverse, SymmetricAndAntisymmetric)
{
  const Geodetic p{45, 126, 200};
  const Geodetic q{45.0078, 126.0063, 235};
  const tnav::Inverse pq = tnav::inverse(p, q);
  const tnav::Inverse qp = tnav::inverse(q, p);
  EXPECT_NEAR(pq.slant_range, qp.slant_range, 1e-9);
  EXPECT_NEAR(pq.horizontal_range, qp.horizontal_range, 1e-9);
  EXPECT_EQ(pq.height_difference, -qp.height_difference);
}

TEST(AzimuthElevation, StaysInRange)
{
  EXPECT_NEAR(tnav::azimuth_elevation({-1e-3, 1, 0}).azimuth, 359.94270422, 1e-6);
  EXPECT_EQ(tnav::azimuth_elevation({-1e-300, 1, 0}).azimuth, 0.0);
  EXPECT_EQ(tnav::azimuth_elevation({0, -1, 0}).azimuth, 180.0);
  EXPECT_EQ(tnav::azimuth_elevation({-1, 0, 0}).azimuth, 270.0);
  EXPECT_EQ(tnav::azimuth_elevation({0, 0, -3}).elevation, -90.0);
}

} // namespace
