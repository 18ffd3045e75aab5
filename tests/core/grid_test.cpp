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
