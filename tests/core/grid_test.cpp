// Grid references against values that follow from the definitions of UTM, UPS and MGRS.

#include <tnav/core/error.hpp>
#include <tnav/core/grid.hpp>

#include <gtest/gtest.h>

namespace
{

TEST(Grid, CentralMeridianOnTheEquator)
{
  // Longitude 3 E is zone 31's central meridian: false easting 500 000 m, northing 0, scale k0.
  const tnav::GridReference ref = tnav::grid_reference({0, 3, 0});
  EXPECT_EQ(ref.zone, 31);
  EXPECT_TRUE(ref.north);
  EXPECT_NEAR(ref.easting, 500000, 1e-6);
  EXPECT_NEAR(ref.northing, 0, 1e-6);
  EXPECT_NEAR(ref.scale, 0.9996, 1e-12);
  EXPECT_NEAR(ref.convergence, 0, 1e-12);
  EXPECT_EQ(ref.zone_name(), "31N");
  // Zone 31 is in column set 1 (A-H): 5th 100 km column is E; row 0 in an odd zone is A.
  EXPECT_EQ(ref.mgrs, "31NEA0000000000");
}

TEST(Grid, SouthernHemisphere)
{
  // Sydney: zone 56 south, false northing 10 000 km.
  const tnav::GridReference ref = tnav::grid_reference({-33.9, 151.2, 20});
  EXPECT_EQ(ref.zone, 56);
  EXPECT_FALSE(ref.north);
  EXPECT_EQ(ref.zone_name(), "56S");
  EXPECT_GT(ref.northing, 6.0e6);
  EXPECT_LT(ref.northing, 1.0e7);
  EXPECT_EQ(ref.mgrs.substr(0, 3), "56H");
}

TEST(Grid, PolarIsUps)
{
  const tnav::GridReference ref = tnav::grid_reference({90, 0, 0});
  EXPECT_EQ(ref.zone, 0);
  EXPECT_EQ(ref.zone_name(), "UPS N");
  EXPECT_NEAR(ref.easting, 2000000, 1e-6);
  EXPECT_NEAR(ref.northing, 2000000, 1e-6);
}

TEST(Grid, RefusesBadLatitude)
{
  EXPECT_THROW((void)tnav::grid_reference({91, 0, 0}), tnav::ParseError);
}

} // namespace

namespace
{

TEST(Grid, ForcedZoneKeepsOneGridAcrossAZoneBoundary)
{
  // 126 E is the boundary of zones 51 and 52. In its own zone a point's grid is the standard one.
  const tnav::GridReference standard = tnav::grid_reference({45, 126.01, 0});
  const tnav::GridReference own = tnav::grid_reference({45, 126.01, 0}, standard.zone, true);
  EXPECT_EQ(standard.zone, 52);
  EXPECT_NEAR(own.easting, standard.easting, 1e-9);
  EXPECT_NEAR(own.northing, standard.northing, 1e-9);
  // West of the boundary, in zone 52's grid: transverse Mercator is symmetric about the central
  // meridian (129 E), so 3.01 deg west and east of it mirror each other's easting about 500 km.
  const tnav::GridReference west = tnav::grid_reference({45, 125.99, 0}, 52, true);
  const tnav::GridReference east = tnav::grid_reference({45, 132.01, 0}, 52, true);
  EXPECT_EQ(west.zone, 52);
  EXPECT_NEAR(west.easting + east.easting, 1.0e6, 1e-6);
  EXPECT_NEAR(west.northing, east.northing, 1e-6);
  EXPECT_NEAR(west.convergence, -east.convergence, 1e-9);
  EXPECT_EQ(west.mgrs.substr(0, 2), "51"); // MGRS stays in the standard zone
  // A point just south of the equator in the northern grid: northing below zero, 10 000 km less.
  const tnav::GridReference south = tnav::grid_reference({-0.001, 129.5, 0});
  const tnav::GridReference north = tnav::grid_reference({-0.001, 129.5, 0}, 52, true);
  EXPECT_FALSE(south.north);
  EXPECT_TRUE(north.north);
  EXPECT_NEAR(north.northing, south.northing - 1.0e7, 1e-6);
  EXPECT_THROW((void)tnav::grid_reference({45, 150, 0}, 52, true), tnav::Error);
}

} // namespace
