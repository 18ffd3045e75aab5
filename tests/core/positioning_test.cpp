// Positioning: hand-worked cases, GeographicLib as independent truth, the batch path, validation,
// and the paper's eq. 9 erratum.

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>

#include <GeographicLib/LocalCartesian.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace
{

using tnav::Attitude;
using tnav::Observation;
using tnav::Vector3;

constexpr double kPi = 3.14159265358979323846;

double rad(double deg)
{
  return deg * kPi / 180;
}

TEST(LineOfSight, CardinalHeadings)
{
  const double d = 1000;
  EXPECT_TRUE(tnav::line_of_sight_enu({0, 0, 0}, d).isApprox(Vector3(0, d, 0)));
  EXPECT_TRUE(tnav::line_of_sight_enu({90, 0, 0}, d).isApprox(Vector3(d, 0, 0)));
  EXPECT_TRUE(tnav::line_of_sight_enu({180, 0, 0}, d).isApprox(Vector3(0, -d, 0)));
  EXPECT_TRUE(tnav::line_of_sight_enu({270, 0, 0}, d).isApprox(Vector3(-d, 0, 0)));
  // Degree-exact: no 6e-14 m residue in the zero components.
  EXPECT_EQ(tnav::line_of_sight_enu({90, 0, 0}, d).y(), 0.0);
  EXPECT_EQ(tnav::line_of_sight_enu({180, 0, 0}, d).x(), 0.0);
}

TEST(LineOfSight, PitchUpAndDown)
{
  for (double heading : {0.0, 37.0, 271.5})
  {
    const Vector3 up = tnav::line_of_sight_enu({heading, 90, 0}, 50);
    EXPECT_EQ(up.x(), 0.0);
    EXPECT_EQ(up.y(), 0.0);
    EXPECT_EQ(up.z(), 50.0);
    EXPECT_EQ(tnav::line_of_sight_enu({heading, -90, 0}, 50).z(), -50.0);
  }
  // Heading 0, pitch 30: north and up in the ratio cos 30 : sin 30.
  const Vector3 v = tnav::line_of_sight_enu({0, 30, 0}, 2);
  EXPECT_NEAR(v.y(), std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(v.z(), 1.0, 1e-15);
}

TEST(LineOfSight, RollDoesNotMoveTheBoresight)
{
  EXPECT_EQ(tnav::line_of_sight_enu({30, 2, 0}, 10), tnav::line_of_sight_enu({30, 2, 45}, 10));
}

TEST(Erratum, PaperEq9IsNotTheBoresight)
{
  // docs/method.md section 9: eq. 9 as printed gives [d sin H, d cos p cos H, -d sin p cos H], which is
  // a vector of length d but not the boresight. At H = 30, p = 2, d = 1 km its up component is
  // -30.2 m instead of +34.9 m. This test keeps anyone from "fixing" tnav back to eq. 9.
  const double h = rad(30);
  const double p = rad(2);
  const double d = 1000;
  const Vector3 eq9(d * std::sin(h), d * std::cos(p) * std::cos(h), -d * std::sin(p) * std::cos(h));
  const Vector3 los = tnav::line_of_sight_enu({30, 2, 0}, d);
  EXPECT_NEAR(eq9.norm(), d, 1e-9);
  EXPECT_NEAR(los.norm(), d, 1e-9);
  EXPECT_NEAR(eq9.z(), -30.2, 0.05);
  EXPECT_NEAR(los.z(), 34.9, 0.05);
  EXPECT_NEAR(los.z(), d * std::sin(p), 1e-9);
  EXPECT_GT((eq9 - los).norm(), 65.0);
}

TEST(Locate, EquatorHandWorked)
{
  // Observer on the equator at lon 0, h 0, looking due east, level, 1 km: the target's ECEF is
  // (a, 1000, 0); its longitude atan(1000 / a) and its height hypot(a, 1000) - a (lat stays 0).
  constexpr double a = 6378137.0;
  const Observation obs{0, {0, 0, 0}, {90, 0, 0}, 1000};
  const tnav::TargetFix fix = tnav::locate(obs);
  EXPECT_NEAR(fix.ecef.x(), a, 1e-9);
  EXPECT_NEAR(fix.ecef.y(), 1000, 1e-9);
  EXPECT_NEAR(fix.ecef.z(), 0, 1e-9);
  EXPECT_NEAR(fix.geodetic.lat, 0, 1e-14);
  EXPECT_NEAR(fix.geodetic.lon, std::atan2(1000.0, a) * 180 / kPi, 1e-13);
  EXPECT_NEAR(fix.geodetic.h, std::hypot(a, 1000.0) - a, 1e-8);
  EXPECT_TRUE(fix.enu.isApprox(Vector3(1000, 0, 0)));
}

TEST(Locate, StraightUpFromThePole)
{
  const tnav::TargetFix fix = tnav::locate({0, {90, 0, 12}, {123, 90, 0}, 100});
  EXPECT_NEAR(fix.geodetic.lat, 90, 1e-12);
  EXPECT_NEAR(fix.geodetic.h, 112, 1e-8);
}

TEST(Locate, AgreesWithLocalCartesian)
{
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> lat(-90, 90);
  std::uniform_real_distribution<double> lon(-180, 360);
  std::uniform_real_distribution<double> h(-100, 10000);
  std::uniform_real_distribution<double> heading(0, 360);
  std::uniform_real_distribution<double> pitch(-90, 90);
  std::uniform_real_distribution<double> range(0.1, 5000);
  for (int i = 0; i < 2000; ++i)
  {
    const Observation obs{0, {lat(rng), lon(rng), h(rng)}, {heading(rng), pitch(rng), 0}, range(rng)};
    const tnav::TargetFix fix = tnav::locate(obs);
    const GeographicLib::LocalCartesian lc(obs.observer.lat, obs.observer.lon, obs.observer.h);
    // Independent line of sight, straight from docs/method.md section 2 in radians.
    const double hh = rad(obs.attitude.heading);
    const double pp = rad(obs.attitude.pitch);
    const Vector3 los = obs.range * Vector3(std::cos(pp) * std::sin(hh), std::cos(pp) * std::cos(hh), std::sin(pp));
    double lat_deg = 0;
    double lon_deg = 0;
    double h_m = 0;
    lc.Reverse(los.x(), los.y(), los.z(), lat_deg, lon_deg, h_m);
    EXPECT_NEAR(fix.geodetic.lat, lat_deg, 1e-11);
    EXPECT_NEAR(std::remainder(fix.geodetic.lon - lon_deg, 360.0), 0.0, 1e-11);
    EXPECT_NEAR(fix.geodetic.h, h_m, 1e-7);
    EXPECT_NEAR((fix.enu - los).norm(), 0.0, 1e-9);
  }
}

TEST(LocateBatch, EqualsOneAtATime)
{
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Observation> in(10007); // not a multiple of any chunk
  for (auto& obs : in)
  {
    obs = {0, {180 * u(rng) - 90, 360 * u(rng) - 180, 1000 * u(rng)}, {360 * u(rng), 180 * u(rng) - 90, 0},
      1 + 2000 * u(rng)};
  }
  for (unsigned threads : {1U, 2U, 3U, 0U})
  {
    std::vector<tnav::TargetFix> out(in.size());
    tnav::locate(in, out, {.threads = threads, .min_chunk = 1000});
    // The batch kernel (batch.hpp) is exact to 1e-8 m, not bit-identical to GeographicLib.
    for (std::size_t i = 0; i < in.size(); ++i)
    {
      const tnav::TargetFix one = tnav::locate(in[i]);
      ASSERT_NEAR((out[i].ecef - one.ecef).norm(), 0, 1e-8) << "threads " << threads << " index " << i;
      ASSERT_NEAR(out[i].geodetic.lat, one.geodetic.lat, 1e-13);
      ASSERT_NEAR(std::remainder(out[i].geodetic.lon - one.geodetic.lon, 360.0), 0, 1e-13);
      ASSERT_NEAR(out[i].geodetic.h, one.geodetic.h, 1e-8);
      ASSERT_NEAR((out[i].enu - one.enu).norm(), 0, 1e-9);
    }
  }
}

TEST(LocateBatch, RefusesMismatchedSpans)
{
  std::vector<Observation> in(3);
  std::vector<tnav::TargetFix> out(2);
  EXPECT_THROW(tnav::locate(in, out), std::invalid_argument);
}

TEST(LocateBatch, NanInNanOut)
{
  std::vector<Observation> in{{0, {45, 126, 0}, {30, 2, 0}, std::nan("")}, {0, {45, 126, 0}, {30, 2, 0}, 10}};
  std::vector<tnav::TargetFix> out(2);
  tnav::locate(in, out);
  EXPECT_TRUE(std::isnan(out[0].geodetic.lat));
  EXPECT_FALSE(std::isnan(out[1].geodetic.lat));
}

void expect_invalid(const Observation& obs, const std::string& field)
{
  try
  {
    tnav::validate(obs);
    ADD_FAILURE() << "accepted an invalid " << field;
  }
  catch (const tnav::ParseError& e)
  {
    EXPECT_EQ(std::string(e.what()).rfind(field + ":", 0), 0U) << e.what();
  }
}

TEST(Validate, NamesTheField)
{
  const Observation good{0, {45, 126, 200}, {30, 2, 0}, 1000};
  EXPECT_NO_THROW(tnav::validate(good));
  Observation bad = good;
  bad.observer.lat = 90.5;
  expect_invalid(bad, "lat");
  bad = good;
  bad.observer.lon = 360;
  expect_invalid(bad, "lon");
  bad = good;
  bad.attitude.pitch = -90.01;
  expect_invalid(bad, "pitch");
  bad = good;
  bad.attitude.heading = std::nan("");
  expect_invalid(bad, "heading");
  bad = good;
  bad.range = 0;
  expect_invalid(bad, "range");
  bad.range = -1;
  expect_invalid(bad, "range");
  bad.range = HUGE_VAL;
  expect_invalid(bad, "range");
}

} // namespace
