// The coordinate reference systems (tnav/core/crs.hpp) against independent truths: GeographicLib's
// UTM for the grid coordinates, the geoid model (its own vgridshift route, tested against the grid
// file in geoid_test.cpp) for the EGM96 height, cs2cs's figures for a compound CRS; what PROJ says
// a CRS is; the refusals (an unknown code, a point outside the area of use) and the warning for
// a transformation whose grid is not installed.

#include <tnav/core/crs.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geoid.hpp>

#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>

#include <string>

namespace
{

std::string error_of(const auto& f)
{
  try
  {
    f();
  }
  catch (const tnav::Error& e)
  {
    return e.what();
  }
  return {};
}

TEST(Crs, UtmWithEgm96HeightsIsGeographicLibsUtmAndTheGeoidsHeight)
{
  const tnav::Crs crs("EPSG:32652+5773");
  for (const tnav::Geodetic g : {tnav::Geodetic{45, 126, 200}, tnav::Geodetic{45.01, 126.3, -20}, tnav::Geodetic{30, 131.5, 1500}})
  {
    const tnav::Vector3 xyz = crs.from_wgs84(g);
    int zone = 0;
    bool north = false;
    double x = 0;
    double y = 0;
    GeographicLib::UTMUPS::Forward(g.lat, g.lon, zone, north, x, y, 52);
    EXPECT_NEAR(xyz.x(), x, 1e-3);
    EXPECT_NEAR(xyz.y(), y, 1e-3);
    EXPECT_NEAR(xyz.z(), g.h - tnav::Geoid::egm96().separation(g.lat, g.lon), 1e-3);
    const tnav::Geodetic back = crs.to_wgs84(xyz);
    EXPECT_NEAR(back.lat, g.lat, 1e-9);
    EXPECT_NEAR(back.lon, g.lon, 1e-9);
    EXPECT_NEAR(back.h, g.h, 1e-4);
  }
  // `echo 45 126 200 | cs2cs -d 4 EPSG:4979 EPSG:32652+5773`
  const tnav::Vector3 xyz = crs.from_wgs84({45, 126, 200});
  EXPECT_NEAR(xyz.x(), 263553.9739, 1e-4);
  EXPECT_NEAR(xyz.y(), 4987329.5047, 1e-4);
  EXPECT_NEAR(xyz.z(), 186.4471, 1e-4);
  EXPECT_TRUE(crs.exact());
  EXPECT_TRUE(crs.warning().empty());
  ASSERT_TRUE(crs.accuracy().has_value());
  EXPECT_EQ(*crs.accuracy(), 1.0); // EPSG's accuracy of "WGS 84 to EGM96 height (1)"
}

TEST(Crs, SaysWhatItIs)
{
  const tnav::Crs utm("EPSG:32652+5773");
  EXPECT_EQ(utm.name(), "WGS 84 / UTM zone 52N + EGM96 height");
  ASSERT_EQ(utm.axes().size(), 3U);
  EXPECT_EQ(utm.axes()[0].abbreviation, "E");
  EXPECT_EQ(utm.axes()[1].direction, "north");
  EXPECT_EQ(utm.axes()[2].unit, "metre");
  EXPECT_EQ(utm.vertical_datum(), "EGM96 geoid");
  EXPECT_TRUE(utm.has_vertical());
  ASSERT_TRUE(utm.area().has_value());
  EXPECT_EQ(utm.area()->west, 126);
  EXPECT_EQ(utm.area()->east, 132);

  // EPSG:4326 is latitude first, then longitude; no vertical part: z is the ellipsoidal height.
  const tnav::Crs geographic("EPSG:4326");
  ASSERT_EQ(geographic.axes().size(), 2U);
  EXPECT_EQ(geographic.axes()[0].abbreviation, "Lat");
  EXPECT_EQ(geographic.axes()[1].abbreviation, "Lon");
  EXPECT_FALSE(geographic.has_vertical());
  const tnav::Vector3 p = geographic.from_wgs84({45, 126, 200});
  EXPECT_NEAR(p.x(), 45, 1e-12);
  EXPECT_NEAR(p.y(), 126, 1e-12);
  EXPECT_NEAR(p.z(), 200, 1e-9);
  EXPECT_NE(geographic.z_meaning().find("no vertical part"), std::string::npos);

  // A US survey foot CRS: its units as it defines them.
  const tnav::Crs feet("EPSG:2263");
  EXPECT_EQ(feet.axes()[0].unit, "US survey foot");

  // A +proj= string is taken as a CRS.
  const tnav::Crs proj_string("+proj=utm +zone=52 +datum=WGS84");
  EXPECT_NEAR(proj_string.from_wgs84({45, 126, 200}).x(), utm.from_wgs84({45, 126, 200}).x(), 1e-6);
}

TEST(Crs, RefusesWhatIsNotACrs)
{
  EXPECT_NE(error_of([] { (void)tnav::Crs("EPSG:9999999"); }).find("PROJ does not know it"), std::string::npos);
  // PROJ would look a bare word up by name ("foo" finds Amersfoort).
  EXPECT_NE(error_of([] { (void)tnav::Crs("foo"); }).find("'foo'"), std::string::npos);
  EXPECT_NE(error_of([] { (void)tnav::Crs(""); }).find("empty"), std::string::npos);
  EXPECT_NE(error_of([] { (void)tnav::Crs("urn:ogc:def:datum:EPSG::6326"); }).find("not a coordinate reference system"), std::string::npos);
}

TEST(Crs, RefusesAPointOutsideItsAreaOfUseAndNamesTheArea)
{
  const tnav::Crs british("EPSG:27700");
  const std::string e = error_of([&] { (void)british.from_wgs84({45, 126, 200}); });
  EXPECT_NE(e.find("outside the area of use"), std::string::npos) << e;
  EXPECT_NE(e.find("United Kingdom"), std::string::npos) << e;
  // UTM 52N is 126 E to 132 E: 0.5 deg beyond its edge is taken, 2 deg is not.
  const tnav::Crs utm("EPSG:32652+5773");
  EXPECT_NO_THROW((void)utm.from_wgs84({45, 125.5, 200}));
  EXPECT_NE(error_of([&] { (void)utm.from_wgs84({45, 124, 200}); }).find("longitudes 126 to 132"), std::string::npos);
  // Back from the CRS: easting and northing swapped land far outside.
  EXPECT_NE(error_of([&] { (void)utm.to_wgs84({4987329.5047, 263553.9739, 186.4}); }).find("outside the area of use"),
    std::string::npos);
}

TEST(Crs, SaysSoWhenTheTransformationIsABallparkOneOrRefusesItStrictly)
{
  // proj-data has no OSTN15 / OSGM15 grids: PROJ falls back to a ballpark transformation.
  const tnav::Crs uk("EPSG:27700+5701");
  EXPECT_FALSE(uk.exact());
  EXPECT_FALSE(uk.accuracy().has_value());
  EXPECT_NE(uk.warning().find("ballpark"), std::string::npos) << uk.warning();
  EXPECT_NE(uk.warning().find("uk_os_OSTN15_NTv2_OSGBtoETRS.tif"), std::string::npos) << uk.warning();
  EXPECT_NE(uk.warning().find("1.038 m"), std::string::npos) << uk.warning();
  EXPECT_NE(error_of([] { (void)tnav::Crs("EPSG:27700+5701", true); }).find("--strict-crs"), std::string::npos);
  // The horizontal part alone has a Helmert transformation of 2 m.
  const tnav::Crs bng("EPSG:27700");
  EXPECT_TRUE(bng.exact());
  EXPECT_TRUE(bng.warning().empty());
  ASSERT_TRUE(bng.accuracy().has_value());
  EXPECT_EQ(*bng.accuracy(), 2.0);
  EXPECT_NO_THROW((void)tnav::Crs("EPSG:27700", true));
}

} // namespace
