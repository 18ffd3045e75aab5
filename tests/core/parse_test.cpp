#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>

#include <GeographicLib/DMS.hpp>

#include <gtest/gtest.h>

#include <string>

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

// Degrees, minutes and seconds: hand-worked values, and GeographicLib's pair reader (DecodeLatLon,
// which sorts the two by their hemispheres) as the independent reading of each form.
TEST(ParseLatitude, DegreesMinutesSecondsAndHemispheres)
{
  const double expected = 45.0 + 30.0 / 60 + 12.5 / 3600; // 45.503472...
  for (const char* text : {"45°30'12.5\"N", "45:30:12.5N", "45d30'12.5\"", "N45:30:12.5", "45°30′12.5″N"})
  {
    EXPECT_NEAR(tnav::parse_latitude(text, "--observer"), expected, 1e-12) << text;
    double lat = 0;
    double lon = 0;
    GeographicLib::DMS::DecodeLatLon(text, "126E", lat, lon);
    EXPECT_NEAR(tnav::parse_latitude(text, "--observer"), lat, 1e-13) << text;
  }
  EXPECT_EQ(tnav::parse_latitude("45.5N", "x"), 45.5);
  EXPECT_EQ(tnav::parse_latitude("45.5S", "x"), -45.5);
  EXPECT_EQ(tnav::parse_latitude("S33:52:00", "x"), -(33 + 52.0 / 60));
  EXPECT_EQ(tnav::parse_latitude("-12.25", "x"), -12.25);
  EXPECT_EQ(tnav::parse_longitude("126°15'W", "x"), -126.25);
  EXPECT_EQ(tnav::parse_longitude("126:15E", "x"), 126.25);
}

TEST(ParseLatitude, RefusesWithTheFieldAndWhatWasExpected)
{
  const std::string minutes = message_of([] { (void)tnav::parse_latitude("45°90'", "--observer"); });
  EXPECT_NE(minutes.find("--observer: latitude '45°90''"), std::string::npos) << minutes;
  EXPECT_NE(minutes.find("minutes 90 not in range [0, 60)"), std::string::npos) << minutes;
  const std::string seconds = message_of([] { (void)tnav::parse_latitude("45:30:60N", "--observer"); });
  EXPECT_NE(seconds.find("seconds 60 not in range [0, 60)"), std::string::npos) << seconds;
  const std::string swapped = message_of([] { (void)tnav::parse_latitude("126E", "--observer"); });
  EXPECT_NE(swapped.find("latitude '126E' has the hemisphere of a longitude (E or W; expected"), std::string::npos)
    << swapped;
  const std::string swapped_lon = message_of([] { (void)tnav::parse_longitude("45N", "--to"); });
  EXPECT_NE(swapped_lon.find("--to: longitude '45N' has the hemisphere of a latitude (N or S"), std::string::npos)
    << swapped_lon;
  const std::string range = message_of([] { (void)tnav::parse_latitude("91:00N", "--from"); });
  EXPECT_EQ(range, "--from: latitude '91:00N' is out of range (expected degrees in [-90, 90])");
  const std::string junk = message_of([] { (void)tnav::parse_latitude("45x", "--from"); });
  EXPECT_NE(junk.find("--from: latitude '45x' is not a number or an angle:"), std::string::npos) << junk;
}

TEST(ParseGeodetic, TakesDmsAndUnits)
{
  const tnav::Geodetic g = tnav::parse_geodetic("45°30'12.5\"N,126:15:00E,656ft", "--observer");
  EXPECT_NEAR(g.lat, 45.0 + 30.0 / 60 + 12.5 / 3600, 1e-12);
  EXPECT_EQ(g.lon, 126.25);
  EXPECT_NEAR(g.h, 656 * 0.3048, 1e-12);
  EXPECT_EQ(tnav::parse_geodetic("45.5S,70W,10m", "p").lon, -70);
  // A latitude and a longitude given the other way round: refused, not swapped silently.
  const std::string swapped = message_of([] { (void)tnav::parse_geodetic("126E,45N,10", "--observer"); });
  EXPECT_NE(swapped.find("--observer: latitude '126E' has the hemisphere of a longitude"), std::string::npos) << swapped;
  const std::string minutes = message_of([] { (void)tnav::parse_geodetic("45°90',126,10", "--observer"); });
  EXPECT_NE(minutes.find("minutes 90 not in range [0, 60)"), std::string::npos) << minutes;
  const std::string height = message_of([] { (void)tnav::parse_geodetic("45,126,10yd", "--observer"); });
  EXPECT_NE(height.find("--observer: '10yd' is not a number or a length (expected"), std::string::npos) << height;
}

TEST(ParseLength, Units)
{
  EXPECT_EQ(tnav::parse_length("1000", "--range"), 1000);
  EXPECT_EQ(tnav::parse_length("1000m", "--range"), 1000);
  EXPECT_NEAR(tnav::parse_length("3280ft", "--range"), 999.744, 1e-9);                // 3280 * 0.3048
  EXPECT_NEAR(tnav::parse_length("3280 usft", "--range"), 3280 * 1200.0 / 3937, 1e-9); // 999.7460...
  EXPECT_NEAR(tnav::parse_length("3280usft", "--range") - tnav::parse_length("3280ft", "--range"), 0.00199949, 1e-8);
  EXPECT_EQ(tnav::parse_length("-2.5m", "h"), -2.5);
  for (const char* bad : {"", "ft", "10yd", "10 f t", "1,5m", "m10"})
  {
    const std::string m = message_of([&] { (void)tnav::parse_length(bad, "--range"); });
    EXPECT_EQ(m, std::string("--range: '") + bad + "' is not a number or a length (expected a number of metres, or with a unit: "
                                                   "1000m, 3280ft, 3280usft)");
  }
}

TEST(ParseAngle, DegreesDmsAndMils)
{
  EXPECT_EQ(tnav::parse_angle("30", "--heading"), 30);
  EXPECT_EQ(tnav::parse_angle("30deg", "--heading"), 30);
  EXPECT_EQ(tnav::parse_angle("1600mil", "--heading"), 90); // a quarter of 6400
  EXPECT_DOUBLE_EQ(tnav::parse_angle("30mil", "--heading"), 1.6875);
  EXPECT_DOUBLE_EQ(tnav::parse_angle("-17.7778mil", "--pitch"), -17.7778 * 0.05625);
  EXPECT_EQ(tnav::parse_angle("30°15'", "--heading"), 30.25);
  EXPECT_EQ(tnav::parse_angle("-2:30", "--pitch"), -2.5);
  const std::string hemisphere = message_of([] { (void)tnav::parse_angle("30N", "--heading"); });
  EXPECT_NE(hemisphere.find("--heading: angle '30N' has a hemisphere"), std::string::npos) << hemisphere;
  const std::string minutes = message_of([] { (void)tnav::parse_angle("2°75'", "--pitch"); });
  EXPECT_NE(minutes.find("--pitch: angle '2°75'' is not a number or an angle: minutes 75 not in range [0, 60)"), std::string::npos)
    << minutes;
  const std::string mil = message_of([] { (void)tnav::parse_angle("xmil", "--pitch"); });
  EXPECT_NE(mil.find("--pitch: 'xmil' is not a number or an angle (expected degrees"), std::string::npos) << mil;
}

TEST(ParseUnits, Names)
{
  EXPECT_EQ(tnav::parse_length_unit("usft", "--units"), tnav::LengthUnit::us_survey_foot);
  EXPECT_EQ(tnav::parse_angle_unit("mil", "--angle-units"), tnav::AngleUnit::mil);
  EXPECT_NE(message_of([] { (void)tnav::parse_length_unit("yd", "--units"); }).find("--units: 'yd' is not a unit of length"),
    std::string::npos);
  EXPECT_NE(message_of([] { (void)tnav::parse_angle_unit("grad", "--angle-units"); })
              .find("--angle-units: 'grad' is not a unit of angle (expected deg or mil"),
    std::string::npos);
}

} // namespace
