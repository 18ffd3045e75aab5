// gpsd's JSON reports (tnav/core/io/gpsd.hpp) decoded, and read by the device-stream reader with
// NmeaOptions::gpsd: hand-written reports in the style gpsd 3.22 sends, hand-worked values.

#include <tnav/core/error.hpp>
#include <tnav/core/io/gpsd.hpp>
#include <tnav/core/io/nmea.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

namespace
{

using tnav::GpsdReport;
using tnav::nmea_sentence;

constexpr double kDay = 1797206400.0; // 2026-12-14T00:00:00Z

tnav::NmeaLog read_gpsd(const std::string& text, tnav::NmeaOptions options = {})
{
  options.gpsd = true;
  std::istringstream in(text);
  return tnav::read_nmea_log(in, "gpsd", options);
}

TEST(Gpsd, DecodesTpv)
{
  const GpsdReport r = tnav::decode_gpsd_report(
    R"({"class":"TPV","device":"/dev/ttyUSB0","status":3,"mode":3,"time":"2026-12-14T10:00:01.250Z","ept":0.005,)"
    R"("lat":45.000001793,"lon":-126.000002710,"altHAE":199.9920,"altMSL":190.1920,"alt":190.1920,)"
    R"("geoidSep":9.800,"eph":15.200})");
  EXPECT_EQ(r.kind, GpsdReport::Kind::tpv);
  ASSERT_TRUE(r.time.has_value());
  EXPECT_DOUBLE_EQ(*r.time, kDay + 36001.25);
  EXPECT_EQ(r.mode, 3);
  EXPECT_EQ(r.status, 3);
  EXPECT_DOUBLE_EQ(r.lat, 45.000001793);
  EXPECT_DOUBLE_EQ(r.lon, -126.000002710);
  EXPECT_DOUBLE_EQ(r.alt_hae, 199.992);
  EXPECT_DOUBLE_EQ(r.alt_msl, 190.192);
  EXPECT_DOUBLE_EQ(r.geoid_sep, 9.8);
  // The older `alt` stands for altMSL; absent members stay unknown.
  const GpsdReport old = tnav::decode_gpsd_report(R"({"class":"TPV","mode":1,"alt":12.5})");
  EXPECT_DOUBLE_EQ(old.alt_msl, 12.5);
  EXPECT_FALSE(old.time.has_value());
  EXPECT_EQ(old.status, -1);
  EXPECT_TRUE(std::isnan(old.lat) && std::isnan(old.alt_hae) && std::isnan(old.geoid_sep));
}

TEST(Gpsd, DecodesAttSkyGstAndOtherClasses)
{
  const GpsdReport att = tnav::decode_gpsd_report(
    R"({"class":"ATT","device":"/dev/ttyUSB0","time":"2026-12-14T10:00:00.100Z","heading":330.19,"mag_st":"N",)"
    R"("pitch":-1.25,"roll":0.5})");
  EXPECT_EQ(att.kind, GpsdReport::Kind::att);
  EXPECT_DOUBLE_EQ(*att.time, kDay + 36000.1);
  EXPECT_DOUBLE_EQ(att.heading, 330.19);
  EXPECT_DOUBLE_EQ(att.pitch, -1.25);
  EXPECT_DOUBLE_EQ(att.roll, 0.5);

  const GpsdReport sky = tnav::decode_gpsd_report(
    R"({"class":"SKY","hdop":0.80,"nSat":3,"uSat":2,"satellites":[{"PRN":3,"used":true}]})");
  EXPECT_EQ(sky.kind, GpsdReport::Kind::sky);
  EXPECT_EQ(sky.satellites_used, 2); // uSat wins
  EXPECT_DOUBLE_EQ(sky.hdop, 0.8);
  const GpsdReport counted = tnav::decode_gpsd_report(
    R"({"class":"SKY","satellites":[{"PRN":3,"used":true},{"PRN":7,"used":false},{"PRN":9,"used":true},{"PRN":11}]})");
  EXPECT_EQ(counted.satellites_used, 2);
  EXPECT_TRUE(std::isnan(counted.hdop));

  const GpsdReport gst = tnav::decode_gpsd_report(
    R"({"class":"GST","time":"2026-12-14T10:00:00.000Z","rms":0.600,"major":0.350,"minor":0.280,)"
    R"("orient":12.500,"lat":0.300,"lon":0.250,"alt":0.600})");
  EXPECT_EQ(gst.kind, GpsdReport::Kind::gst);
  EXPECT_DOUBLE_EQ(gst.sigma_lat, 0.3);
  EXPECT_DOUBLE_EQ(gst.sigma_lon, 0.25);
  EXPECT_DOUBLE_EQ(gst.sigma_alt, 0.6);

  const GpsdReport version =
    tnav::decode_gpsd_report(R"({"class":"VERSION","release":"3.22","rev":"3.22","proto_major":3,"proto_minor":14})");
  EXPECT_EQ(version.kind, GpsdReport::Kind::other);
  EXPECT_EQ(version.class_name, "VERSION");
}

TEST(Gpsd, FixQualityOfModeAndStatus)
{
  EXPECT_EQ(tnav::gpsd_fix_quality(0, 2), 0); // mode unknown
  EXPECT_EQ(tnav::gpsd_fix_quality(1, 2), 0); // no fix
  EXPECT_EQ(tnav::gpsd_fix_quality(3, -1), 1);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 0), 1);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 1), 1);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 2), 2);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 3), 4);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 4), 5);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 5), 6);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 6), 6);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 7), 7);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 8), 8);
  EXPECT_EQ(tnav::gpsd_fix_quality(3, 9), 3);
}

TEST(Gpsd, TimesAreIsoUtc)
{
  EXPECT_DOUBLE_EQ(*tnav::parse_gpsd_time("2026-12-14T00:00:00Z"), kDay);
  EXPECT_DOUBLE_EQ(*tnav::parse_gpsd_time("2026-12-14T23:59:59.5Z"), kDay + 86399.5);
  for (const char* bad : {"2026-12-14 10:00:00Z", "2026-12-14T10:00:00", "2026-02-30T10:00:00Z",
         "2026-12-14T24:00:00Z", "2026-12-14T10:00:00.Z", "2026-12-14T10:00:0xZ", ""})
  {
    EXPECT_FALSE(tnav::parse_gpsd_time(bad).has_value()) << bad;
  }
}

TEST(Gpsd, BadReportsAreParseErrorsNamingWhatIsWrong)
{
  const auto message = [](const std::string& line) {
    try
    {
      (void)tnav::decode_gpsd_report(line);
    }
    catch (const tnav::ParseError& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"class":"TPV","mode":3)").find("not JSON"), std::string::npos);
  EXPECT_NE(message("[1,2]").find("not a JSON object"), std::string::npos);
  EXPECT_NE(message(R"({"class":7})").find("no \"class\" string"), std::string::npos);
  EXPECT_NE(message(R"({"class":"TPV","lat":"45"})").find("gpsd TPV lat: \"45\" (expected degrees"), std::string::npos);
  EXPECT_NE(message(R"({"class":"TPV","lat":91})").find("gpsd TPV lat: 91"), std::string::npos);
  EXPECT_NE(message(R"({"class":"TPV","mode":3.5})").find("gpsd TPV mode"), std::string::npos);
  EXPECT_NE(message(R"({"class":"TPV","time":"yesterday"})").find("gpsd TPV time"), std::string::npos);
  EXPECT_NE(message(R"({"class":"ATT","heading":361})").find("gpsd ATT heading"), std::string::npos);
  EXPECT_NE(message(R"({"class":"SKY","satellites":[{"used":1}]})").find("gpsd SKY satellites used"),
    std::string::npos);
  const std::string big = R"({"class":"DEVICE","path":")" + std::string(tnav::kMaxGpsdReport, 'x') + R"("})";
  EXPECT_NE(message(big).find("bytes (expected at most 65536)"), std::string::npos);
}

/// A gpsd stream as tnav reads it: JSON reports between its devices' raw sentences.
TEST(Gpsd, ReportsGiveTheFixDateAttitudeAndHealthOfAShot)
{
  tnav::NmeaOptions options;
  options.attitude_source = tnav::AttitudeSource::ins;
  const std::string text =
    std::string(R"({"class":"VERSION","release":"3.22","rev":"3.22","proto_major":3,"proto_minor":14})") + "\n" +
    R"({"class":"WATCH","enable":true,"json":true,"nmea":true})" + "\n" +
    // Passed through and carried by the reports: not read a second time (its position is not the TPV's).
    nmea_sentence("GPGGA,100000.00,4600.0000000,N,12600.0000000,E,1,12,0.9,190.000,M,10.000,M,,") + "\n" +
    R"({"class":"TPV","mode":3}")" "\n" // no time yet: nothing to place
    R"({"class":"TPV","status":2,"mode":3,"time":"2026-12-14T10:00:00.000Z","lat":45.0,"lon":126.0,)"
    R"("altHAE":200.0,"altMSL":190.0,"geoidSep":10.0})" "\n"
    R"({"class":"GST","time":"2026-12-14T10:00:00.000Z","lat":0.25,"lon":0.35,"alt":0.70})" "\n"
    R"({"class":"SKY","hdop":0.9,"uSat":12})" "\n"
    R"({"class":"ATT","heading":30.0,"pitch":-1.0,"roll":0.5})" "\n" +
    nmea_sentence("PTNAV,TGT,mast,target") + "\n" + nmea_sentence("PLTIT,HV,99.98,M,,D,,D,100.00,M") + "\n" +
    R"({"class":"TPV","status":2,"mode":3,"time":"2026-12-14T10:00:01.000Z","lat":45.00001,"lon":126.0,)"
    R"("altHAE":202.0})" "\n"
    R"({"class":"ATT","heading":32.0,"pitch":-2.0})" "\n";
  const tnav::NmeaLog log = read_gpsd(text, options);
  // The line `{"class":"TPV","mode":3}"` has a stray quote: malformed, counted, and the stream goes on.
  ASSERT_EQ(log.issues.size(), 1U);
  EXPECT_EQ(log.issues[0].kind, tnav::NmeaIssueKind::malformed);
  EXPECT_NE(log.issues[0].message.find("gpsd:4: gpsd report is not JSON"), std::string::npos) << log.issues[0].message;
  ASSERT_EQ(log.shots.size(), 1U);
  const tnav::NmeaShot& shot = log.shots[0];
  EXPECT_EQ(shot.sighting.name, "mast");
  EXPECT_DOUBLE_EQ(shot.sighting.observation.time, kDay + 36000.0);
  EXPECT_DOUBLE_EQ(shot.sighting.observation.observer.lat, 45.0);
  EXPECT_DOUBLE_EQ(shot.sighting.observation.observer.lon, 126.0);
  EXPECT_DOUBLE_EQ(shot.sighting.observation.observer.h, 200.0);
  EXPECT_DOUBLE_EQ(shot.sighting.observation.attitude.heading, 30.0);
  EXPECT_DOUBLE_EQ(shot.sighting.observation.attitude.pitch, -1.0);
  EXPECT_DOUBLE_EQ(shot.sighting.observation.attitude.roll, 0.5);
  EXPECT_DOUBLE_EQ(shot.sighting.observation.range, 100.0);
  EXPECT_EQ(shot.fix_quality, 2); // gpsd status 2: DGPS
  EXPECT_DOUBLE_EQ(shot.geoid_separation, 10.0);
  EXPECT_DOUBLE_EQ(shot.sigma.east, 0.35);
  EXPECT_DOUBLE_EQ(shot.sigma.north, 0.25);
  EXPECT_DOUBLE_EQ(shot.sigma.up, 0.70);
  EXPECT_EQ(log.counts.gpsd_carried, 1U);
  EXPECT_EQ(log.counts.gpsd_reports, 6U);
  EXPECT_EQ(log.counts.gpsd_unused.at("VERSION"), 1U);
  EXPECT_EQ(log.counts.gpsd_unused.at("WATCH"), 1U);
  EXPECT_EQ(log.counts.unknown, 0U);
  EXPECT_EQ(log.counts.noise, 0U);

  tnav::NmeaReader reader("gpsd", [] {
    tnav::NmeaOptions o;
    o.gpsd = true;
    return o;
  }());
  (void)reader.feed_data(text);
  const tnav::NmeaHealth h = reader.health();
  EXPECT_EQ(h.gga_quality, 2);
  EXPECT_EQ(h.satellites, 12);
  EXPECT_DOUBLE_EQ(h.hdop, 0.9);
  EXPECT_TRUE(h.dated);
  EXPECT_EQ(h.fixes, 2U);
  EXPECT_EQ(h.attitude_samples, 2U);
}

TEST(Gpsd, HeightsFromAltMslGeoidSepOrTheGeoidModel)
{
  const auto shot_h = [](const std::string& tpv, std::vector<std::string>* notes = nullptr) {
    const std::string text =
      R"({"class":"TPV","mode":3,"time":"2026-12-14T10:00:00.000Z","lat":45.0,"lon":126.0)" +
      (tpv.empty() ? "" : "," + tpv) + "}\n" +
      nmea_sentence("PLTIT,HV,100.00,M,45.00,D,0.00,D,100.00,M") + "\n";
    const tnav::NmeaLog log = read_gpsd(text);
    if (notes != nullptr)
    {
      *notes = log.notes;
    }
    return log.shots.size() == 1 ? log.shots[0].sighting.observation.observer.h : std::nan("");
  };
  EXPECT_DOUBLE_EQ(shot_h(R"("altHAE":203.5,"altMSL":190.0,"geoidSep":13.0)"), 203.5); // altHAE wins
  EXPECT_DOUBLE_EQ(shot_h(R"("altMSL":190.0,"geoidSep":13.0)"), 203.0);
  EXPECT_DOUBLE_EQ(shot_h(R"("alt":190.0,"geoidSep":-2.5)"), 187.5);
  std::vector<std::string> notes;
  // EGM96 at 45 N 126 E: N = 13.553 m (docs/developer-guide.md, "The geoid").
  EXPECT_NEAR(shot_h(R"("altMSL":190.0)", &notes), 203.553, 1e-3);
  ASSERT_EQ(notes.size(), 1U);
  EXPECT_NE(notes[0].find("gpsd TPV without altHAE or geoidSep: the altitude is taken as above mean sea level"),
    std::string::npos)
    << notes[0];
  EXPECT_TRUE(std::isnan(shot_h(""))); // no height at all: the fix is refused, the shot with it
}

TEST(Gpsd, FixesTheReaderRefusesFromTpvToo)
{
  const auto read_tpv = [](const std::string& members, tnav::NmeaOptions options = {}) {
    // A fix an hour before dates the stream; the TPV read is the only one near the shot.
    return read_gpsd(R"({"class":"TPV","mode":3,"time":"2026-12-14T09:00:00.000Z","lat":45.0,"lon":126.0,"altHAE":1})"
                     "\n"
                     R"({"class":"TPV","time":"2026-12-14T10:00:00.000Z","lat":45.0,"lon":126.0,"altHAE":200.0,)" +
                       members + "}\n" + nmea_sentence("PLTIT,HV,100.00,M,45.00,D,0.00,D,100.00,M") + "\n",
      options);
  };
  for (const auto& [members, reason] : std::vector<std::pair<std::string, std::string>>{
         {R"("mode":1)", "gpsd TPV mode 1 (no fix)"},
         {R"("mode":2)", "gpsd TPV mode 2 (a 2D fix: its height is not measured)"},
         {R"("mode":3,"status":7)", "gpsd TPV status 7 (time only, a surveyed position)"},
         {R"("mode":3,"status":8)", "gpsd TPV status 8 (simulated)"}})
  {
    const tnav::NmeaLog log = read_tpv(members);
    EXPECT_TRUE(log.shots.empty()) << members;
    EXPECT_EQ(log.counts.refused_fixes, 1U) << members;
    ASSERT_EQ(log.issues.size(), 1U) << members;
    EXPECT_NE(log.issues[0].message.find("the gpsd TPV at line 2 (0.00 s from it) was refused: " + reason),
      std::string::npos)
      << log.issues[0].message;
  }
  // Dead reckoning (status 5) is used with a note, or refused when asked.
  const tnav::NmeaLog dr = read_tpv(R"("mode":3,"status":5)");
  ASSERT_EQ(dr.shots.size(), 1U);
  EXPECT_EQ(dr.shots[0].fix_quality, 6);
  EXPECT_EQ(dr.counts.dead_reckoning, 1U);
  tnav::NmeaOptions refuse;
  refuse.refuse_dead_reckoning = true;
  EXPECT_TRUE(read_tpv(R"("mode":3,"status":5)", refuse).shots.empty());
}

TEST(Gpsd, WithoutTheOptionAReportIsNoise)
{
  std::istringstream in(R"({"class":"TPV","mode":3,"time":"2026-12-14T10:00:00.000Z","lat":45.0,"lon":126.0})"
                        "\n");
  const tnav::NmeaLog log = tnav::read_nmea_log(in, "file");
  EXPECT_EQ(log.counts.noise, 1U);
  EXPECT_EQ(log.counts.gpsd_reports, 0U);
}

} // namespace
