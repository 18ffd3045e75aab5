#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>

#include <gtest/gtest.h>

namespace
{

std::string message_of(const auto& f)
{
  try
  {
    f();
  }
  catch (const tnav::ParseError& e)
  {
    return e.what();
  }
  return "(no error)";
}

TEST(ParseNumber, Accepts)
{
  EXPECT_EQ(tnav::parse_number("-2.5", "x"), -2.5);
  EXPECT_EQ(tnav::parse_number("+3", "x"), 3);
  EXPECT_EQ(tnav::parse_number(" 4 ", "x"), 4);
  EXPECT_EQ(tnav::parse_number("1e3", "x"), 1000);
}

TEST(ParseNumber, RefusesWithTheFieldAndValue)
{
  for (const char* bad : {"", "abc", "1.2.3", "nan", "inf", "1e999", "2,5", "--3"})
  {
    const std::string m = message_of([&] { (void)tnav::parse_number(bad, "--pitch"); });
    EXPECT_EQ(m, std::string("--pitch: '") + bad + "' is not a number (expected a finite decimal number)");
  }
}

TEST(ParseGeodetic, Accepts)
{
  const tnav::Geodetic g = tnav::parse_geodetic("-33.9,151.2,20", "--observer");
  EXPECT_EQ(g.lat, -33.9);
  EXPECT_EQ(g.lon, 151.2);
  EXPECT_EQ(g.h, 20);
  EXPECT_EQ(tnav::parse_geodetic("0, 359.5, -100", "p").lon, 359.5);
}

TEST(ParseGeodetic, Refuses)
{
  EXPECT_EQ(message_of([] { (void)tnav::parse_geodetic("45,126", "--observer"); }),
    "--observer: '45,126' is not a position (expected LAT,LON,H: degrees, degrees, metres)");
  EXPECT_EQ(message_of([] { (void)tnav::parse_geodetic("45,126,1,2", "--observer"); }),
    "--observer: '45,126,1,2' is not a position (expected LAT,LON,H: degrees, degrees, metres)");
  EXPECT_EQ(message_of([] { (void)tnav::parse_geodetic("95,126,1", "--from"); }),
    "--from: latitude 95 in '95,126,1' is out of range (expected degrees in [-90, 90])");
  EXPECT_EQ(message_of([] { (void)tnav::parse_geodetic("45,360,1", "--to"); }),
    "--to: longitude 360 in '45,360,1' is out of range (expected degrees in [-180, 360))");
  EXPECT_EQ(message_of([] { (void)tnav::parse_geodetic("45,x,1", "--to"); }),
    "--to: '45,x,1' has longitude 'x', which is not a number (expected LAT,LON,H: degrees, degrees, metres)");
}

} // namespace
