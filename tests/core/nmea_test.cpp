// The device-stream reader: sentences, checksums, units, interpolation, naming, issues, and the
// simulated survey read back against its truth.

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/io/nmea.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/simulation/nmea_simulation.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace
{

using tnav::nmea_sentence;

tnav::NmeaLog read(const std::string& text, tnav::NmeaOptions options = {})
{
  std::istringstream in(text);
  return tnav::read_nmea_log(in, "log.nmea", options);
}

/// A minimal stream: a date, two fixes 1 s apart, attitude at 10:00:00.0 and 10:00:01.0.
std::string preamble()
{
  return nmea_sentence("GPRMC,100000.00,A,4500.0000000,N,12600.0000000,E,0.0,0.0,141226,,,A") + "\n" +
         nmea_sentence("GPGGA,100000.00,4500.0000000,N,12600.0000000,E,1,12,0.9,190.000,M,10.000,M,,") + "\n" +
         nmea_sentence("GPGST,100000.00,0.5,0.3,0.3,0.0,0.25,0.35,0.70") + "\n" +
         nmea_sentence("PASHR,100000.00,030.00,T,+0.50,-1.00,+0.00,0.050,0.100,0.200,2,1") + "\n";
}

std::string second_epoch()
{
  return nmea_sentence("GPGGA,100001.00,4500.0006000,N,12600.0000000,E,1,12,0.9,192.000,M,10.000,M,,") + "\n" +
         nmea_sentence("PASHR,100001.00,032.00,T,+0.50,-2.00,+0.00,0.050,0.100,0.200,2,1") + "\n";
}

TEST(Nmea, Checksum)
{
  // The example of the NMEA standard's GGA.
  EXPECT_EQ(nmea_sentence("GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,"),
    "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*76");
}

TEST(Nmea, ShotWithLaserAttitudeAndEllipsoidalHeight)
{
  const auto log = read(preamble() + nmea_sentence("PTNAV,TGT,mast,target") + "\n" +
                        nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\n" + second_epoch());
  ASSERT_EQ(log.shots.size(), 1U) << (log.issues.empty() ? "" : log.issues[0].message);
  const tnav::Sighting& s = log.shots[0].sighting;
  EXPECT_EQ(s.name, "mast");
  EXPECT_EQ(s.kind, tnav::SightingKind::target);
  EXPECT_EQ(s.line, 6U);
  EXPECT_DOUBLE_EQ(s.observation.time, 1797242400.0);
  EXPECT_DOUBLE_EQ(s.observation.observer.lat, 45.0);
  EXPECT_DOUBLE_EQ(s.observation.observer.h, 200.0); // altitude 190 + geoid separation 10
  EXPECT_DOUBLE_EQ(s.observation.attitude.heading, 45.0);
  EXPECT_DOUBLE_EQ(s.observation.attitude.pitch, 1.0);
  EXPECT_DOUBLE_EQ(s.observation.attitude.roll, 0.5);
  EXPECT_DOUBLE_EQ(s.observation.range, 100.0);
  EXPECT_DOUBLE_EQ(log.shots[0].sigma.east, 0.35);
  EXPECT_DOUBLE_EQ(log.shots[0].sigma.north, 0.25);
  EXPECT_DOUBLE_EQ(log.shots[0].sigma.up, 0.70);
  EXPECT_TRUE(std::isnan(log.shots[0].sigma.heading)); // the laser's compass, not the INS
  EXPECT_EQ(log.counts.shots, 1U);
  EXPECT_TRUE(log.issues.empty());
}

TEST(Nmea, InterpolatesFixAndInsAttitudeToTheShot)
{
  // A shot at 10:00:00.50 with an empty azimuth: position and heading halfway between samples.
  const std::string mid = nmea_sentence("PASHR,100000.50,031.00,T,+0.50,-1.50,+0.00,0.050,0.100,0.200,2,1") + "\n";
  const auto log = read(preamble() + mid + nmea_sentence("PLTIT,HV,30.00,F,,D,-1.00,D,30.00,F,") + "\n" + second_epoch());
  ASSERT_EQ(log.shots.size(), 1U) << (log.issues.empty() ? "" : log.issues[0].message);
  const tnav::Observation& o = log.shots[0].sighting.observation;
  EXPECT_DOUBLE_EQ(o.time, 1797242400.5);
  EXPECT_NEAR(o.observer.lat, 45.0 + 0.0003 / 60, 1e-12);
  EXPECT_NEAR(o.observer.h, 201.0, 1e-9);
  EXPECT_DOUBLE_EQ(o.attitude.heading, 31.0); // from the INS: the azimuth was empty
  EXPECT_DOUBLE_EQ(o.attitude.pitch, -1.0);   // the laser's inclination
  EXPECT_NEAR(o.range, 30 * 0.3048, 1e-12);   // feet
  EXPECT_DOUBLE_EQ(log.shots[0].sigma.heading, 0.2);
  EXPECT_EQ(log.shots[0].sighting.name, "T1");
}

TEST(Nmea, InsAttitudeSourceAndYards)
{
  tnav::NmeaOptions options;
  options.attitude_source = tnav::AttitudeSource::ins;
  const auto log = read(preamble() + nmea_sentence("PLTIT,HV,100.00,Y,10.00,D,5.00,D,100.00,Y") + "\n" + second_epoch(), options);
  ASSERT_EQ(log.shots.size(), 1U);
  const tnav::Observation& o = log.shots[0].sighting.observation;
  EXPECT_DOUBLE_EQ(o.attitude.heading, 30.0);
  EXPECT_DOUBLE_EQ(o.attitude.pitch, -1.0);
  EXPECT_NEAR(o.range, 91.44, 1e-12);
  EXPECT_DOUBLE_EQ(log.shots[0].sigma.pitch, 0.1);
}

TEST(Nmea, HeadingWrapsAcrossNorth)
{
  const std::string text =
    nmea_sentence("GPRMC,100000.00,A,4500.0000000,N,12600.0000000,E,0.0,0.0,141226,,,A") + "\n" +
    nmea_sentence("GPGGA,100000.00,4500.0000000,N,12600.0000000,E,1,12,0.9,190.000,M,10.000,M,,") + "\n" +
    nmea_sentence("PASHR,100000.00,359.00,T,+0.00,+0.00,+0.00,,,,2") + "\n" +
    nmea_sentence("PASHR,100000.20,001.00,T,+0.00,+0.00,+0.00,,,,2") + "\n" +
    nmea_sentence("PASHR,100000.10,359.90,T,+0.00,+0.00,+0.00,,,,2") + "\n" + // late: sorted in
    nmea_sentence("PLTIT,HV,,M,,D,,D,50.00,M") + "\n" +
    nmea_sentence("GPGGA,100001.00,4500.0000000,N,12600.0000000,E,1,12,0.9,190.000,M,10.000,M,,") + "\n";
  const auto log = read(text);
  ASSERT_EQ(log.shots.size(), 1U) << (log.issues.empty() ? "" : log.issues[0].message);
  EXPECT_NEAR(log.shots[0].sighting.observation.attitude.heading, 1.0, 1e-12); // clock at .20
}

TEST(Nmea, BadAndUnknownLinesAreCountedNotFatal)
{
  std::string bad = nmea_sentence("GPGGA,100000.50,4500.0000000,N,12600.0000000,E,1,12,0.9,190.000,M,10.000,M,,");
  bad.back() = bad.back() == '0' ? '1' : '0';
  const std::string text = preamble() + bad + "\n" +
                           "$GPGGA,100000.50,4500.0000000,N\n" +                  // no checksum
                           nmea_sentence("GPGSV,1,1,01,03,03,111,00") + "\n" +     // not read
                           nmea_sentence("GPGGA,1000,4500.0,N,12600.0,E,1,12,0.9,1,M,1,M,,") + "\n" + // bad time
                           nmea_sentence("PLTIT,HV,10.00,Q,45.00,D,1.00,D,10.00,Q") + "\n" +          // unit
                           nmea_sentence("PLTIT,HT,10.00,F") + "\n" +                                   // not HV
                           "garbage\n" + nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\n" +
                           second_epoch();
  const auto log = read(text);
  EXPECT_EQ(log.shots.size(), 1U);
  EXPECT_EQ(log.counts.bad_checksum, 2U);
  // Well-formed but not read: counted by type, not issues of their lines.
  EXPECT_EQ(log.counts.unknown, 2U);
  EXPECT_EQ(log.counts.unknown_types.at("GSV"), 1U);
  EXPECT_EQ(log.counts.unknown_types.at("PLTIT,HT"), 1U);
  EXPECT_EQ(log.counts.malformed, 2U);
  // "garbage" is no sentence at all: noise, not a malformed sentence.
  EXPECT_EQ(log.counts.noise, 1U);
  EXPECT_EQ(log.counts.first_noise_line, 11U);
  ASSERT_EQ(log.issues.size(), 4U);
  EXPECT_EQ(log.issues[0].line, 5U);
  EXPECT_NE(log.issues[0].message.find("log.nmea:5: checksum"), std::string::npos) << log.issues[0].message;
  EXPECT_NE(log.issues[1].message.find("log.nmea:6: '$GPGGA,100000.50,4500.0000000,N' has no checksum"), std::string::npos)
    << log.issues[1].message;
  EXPECT_NE(log.issues[2].message.find("'1000' is not a time of day"), std::string::npos) << log.issues[2].message;
  EXPECT_NE(log.issues[3].message.find("expected F, Y or M"), std::string::npos) << log.issues[3].message;
  const auto summary = tnav::nmea_summary(log.counts, "log.nmea");
  ASSERT_EQ(summary.size(), 3U);
  EXPECT_EQ(summary[0].rfind("log.nmea: 1 GSV sentence not used", 0), 0U) << summary[0];
  EXPECT_NE(summary[2].find("the first is line 11"), std::string::npos) << summary[2];
}

TEST(Nmea, StaleFixOrAttitudeRejectsTheShotWithTheReason)
{
  // The only fix is 5 s before the shot.
  const std::string text = preamble() +
                           nmea_sentence("PASHR,100005.00,030.00,T,+0.50,-1.00,+0.00,0.050,0.100,0.200,2,1") + "\n" +
                           nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\n";
  const auto log = read(text);
  EXPECT_TRUE(log.shots.empty());
  ASSERT_EQ(log.counts.rejected, 1U);
  EXPECT_NE(log.issues[0].message.find("no GNSS fix (GGA) within 1 s of the shot (the nearest is 5.00 s away)"),
    std::string::npos)
    << log.issues[0].message;

  // A shot with an empty azimuth and no heading near it.
  const std::string no_heading = nmea_sentence("GPRMC,100000.00,A,4500.0,N,12600.0,E,0.0,0.0,141226,,,A") + "\n" +
                                 nmea_sentence("GPGGA,100000.00,4500.0,N,12600.0,E,1,12,0.9,190.0,M,10.0,M,,") + "\n" +
                                 nmea_sentence("PLTIT,HV,,M,,D,1.00,D,100.00,M") + "\n";
  const auto log2 = read(no_heading);
  ASSERT_EQ(log2.counts.rejected, 1U);
  EXPECT_NE(log2.issues[0].message.find("no INS heading (PASHR, HDT or THS) in the stream yet"), std::string::npos)
    << log2.issues[0].message;

  // No RMC: no date.
  const auto log3 = read(nmea_sentence("GPGGA,100000.00,4500.0,N,12600.0,E,1,12,0.9,190.0,M,10.0,M,,") + "\n" +
                         nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\n");
  ASSERT_EQ(log3.counts.rejected, 1U);
  EXPECT_NE(log3.issues[0].message.find("no date yet"), std::string::npos) << log3.issues[0].message;
}

TEST(Nmea, NamingAndReferenceShots)
{
  const std::string shot = nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\n";
  const auto log = read(preamble() + shot + nmea_sentence("PTNAV,TGT,REF1,reference") + "\n" + shot + shot +
                        nmea_sentence("PTNAV,TGT,,") + "\n" + shot + nmea_sentence("PTNAV,TGT,truck,T") + "\n" +
                        shot + nmea_sentence("PTNAV,TGT,x,Q") + "\n" + second_epoch());
  ASSERT_EQ(log.shots.size(), 5U);
  EXPECT_EQ(log.shots[0].sighting.name, "T1");
  EXPECT_EQ(log.shots[1].sighting.name, "REF1");
  EXPECT_EQ(log.shots[1].sighting.kind, tnav::SightingKind::reference);
  EXPECT_EQ(log.shots[2].sighting.name, "REF1");
  EXPECT_EQ(log.shots[3].sighting.name, "T2");
  EXPECT_EQ(log.shots[3].sighting.kind, tnav::SightingKind::target);
  EXPECT_EQ(log.shots[4].sighting.name, "truck");
  EXPECT_EQ(log.counts.malformed, 1U);
}

// PTNAV's optional motion field gives the motion of the shots it names; a bad one, or one for a
// reference, is malformed.
TEST(Nmea, PtnavGivesTheMotion)
{
  const std::string shot = nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\n";
  const auto log = read(preamble() + nmea_sentence("PTNAV,TGT,truck,target,moving") + "\n" + shot + shot +
                        nmea_sentence("PTNAV,TGT,mast,T,static") + "\n" + shot + nmea_sentence("PTNAV,TGT,pole,T") +
                        "\n" + shot + nmea_sentence("PTNAV,TGT,x,T,parked") + "\n" +
                        nmea_sentence("PTNAV,TGT,R1,R,moving") + "\n" + second_epoch());
  ASSERT_EQ(log.shots.size(), 4U);
  EXPECT_EQ(log.shots[0].sighting.motion, tnav::Motion::moving);
  EXPECT_EQ(log.shots[1].sighting.motion, tnav::Motion::moving);
  EXPECT_EQ(log.shots[2].sighting.motion, tnav::Motion::static_target);
  EXPECT_FALSE(log.shots[3].sighting.motion.has_value());
  EXPECT_EQ(log.counts.malformed, 2U);
}

TEST(Nmea, MidnightRollsTheDateOver)
{
  const std::string text =
    nmea_sentence("GPRMC,235959.50,A,4500.0,N,12600.0,E,0.0,0.0,141226,,,A") + "\n" +
    nmea_sentence("GPGGA,235959.50,4500.0,N,12600.0,E,1,12,0.9,190.0,M,10.0,M,,") + "\n" +
    nmea_sentence("GPGGA,000000.50,4500.0,N,12600.0,E,1,12,0.9,190.0,M,10.0,M,,") + "\n" +
    nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\n";
  const auto log = read(text);
  ASSERT_EQ(log.shots.size(), 1U);
  EXPECT_DOUBLE_EQ(log.shots[0].sighting.observation.time, 1797242400.0 + 14 * 3600 + 0.5);
}

TEST(Nmea, IncrementalReaderWaitsForTheNextSamples)
{
  tnav::NmeaReader reader("live");
  std::istringstream in(preamble());
  std::string line;
  while (std::getline(in, line))
  {
    EXPECT_TRUE(reader.feed(line).empty());
  }
  EXPECT_TRUE(reader.feed(nmea_sentence("PASHR,100000.50,031.00,T,+0.50,-1.50,+0.00,0.050,0.100,0.200,2,1")).empty());
  EXPECT_TRUE(reader.feed(nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M")).empty()); // fix at .0 only
  const auto shots = reader.feed(nmea_sentence("GPGGA,100001.00,4500.0006000,N,12600.0000000,E,1,12,0.9,192.000,M,10.000,M,,"));
  ASSERT_EQ(shots.size(), 1U);
  EXPECT_NEAR(shots[0].sighting.observation.observer.h, 201.0, 1e-9);
  EXPECT_TRUE(reader.finish().empty());
}

TEST(Nmea, HealthFollowsTheLatestGgaFixAttitudeAndWaitingShots)
{
  tnav::NmeaReader reader("live");
  tnav::NmeaHealth h = reader.health();
  EXPECT_EQ(h.gga_quality, -1);
  EXPECT_EQ(h.satellites, -1);
  EXPECT_TRUE(std::isnan(h.hdop));
  EXPECT_TRUE(std::isnan(h.fix_behind));
  EXPECT_TRUE(std::isnan(h.attitude_behind));
  EXPECT_FALSE(h.dated);
  std::istringstream in(preamble());
  std::string line;
  while (std::getline(in, line))
  {
    (void)reader.feed(line);
  }
  (void)reader.feed(nmea_sentence("PASHR,100000.50,031.00,T,+0.50,-1.50,+0.00,0.050,0.100,0.200,2,1"));
  (void)reader.feed(nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M"));
  h = reader.health();
  EXPECT_EQ(h.gga_quality, 1);
  EXPECT_EQ(h.satellites, 12);
  EXPECT_DOUBLE_EQ(h.hdop, 0.9);
  EXPECT_EQ(h.fixes, 1U);
  EXPECT_EQ(h.attitude_samples, 2U);
  EXPECT_DOUBLE_EQ(h.fix_behind, 0.5); // the clock is at the PASHR of 10:00:00.50
  EXPECT_DOUBLE_EQ(h.attitude_behind, 0.0);
  EXPECT_EQ(h.waiting, 1U); // the shot waits for the fix after it
  EXPECT_TRUE(h.dated);
  EXPECT_FALSE(h.date_given);
  // A no-fix GGA is the latest GGA, with its empty fields unknown; the last usable fix stays.
  ASSERT_EQ(reader.feed(nmea_sentence("GPGGA,100001.00,4500.0006000,N,12600.0000000,E,1,09,1.4,192.000,M,10.000,M,,")).size(), 1U);
  (void)reader.feed(nmea_sentence("GPGGA,100002.00,,,,,0,,,,,,,,"));
  h = reader.health();
  EXPECT_EQ(h.gga_quality, 0);
  EXPECT_EQ(h.satellites, -1);
  EXPECT_TRUE(std::isnan(h.hdop));
  EXPECT_EQ(h.fixes, 2U);
  EXPECT_DOUBLE_EQ(h.fix_behind, 1.0);
  EXPECT_EQ(h.waiting, 0U);
  EXPECT_EQ(tnav::gga_quality_name(4), "RTK fixed");
  EXPECT_EQ(tnav::gga_quality_name(6), "dead reckoning");
}

TEST(Nmea, HealthSaysWhenTheDateIsTheOneGiven)
{
  tnav::NmeaReader reader("live");
  (void)reader.feed(nmea_sentence("GPGGA,100000.00,4500.0000000,N,12600.0000000,E,4,14,0.8,190.000,M,10.000,M,,"));
  EXPECT_FALSE(reader.health().dated);
  reader.set_date(std::chrono::year_month_day{std::chrono::year{2026}, std::chrono::month{12}, std::chrono::day{14}});
  EXPECT_TRUE(reader.health().dated);
  EXPECT_TRUE(reader.health().date_given);
  EXPECT_EQ(reader.health().gga_quality, 4);
}

TEST(Nmea, DetectsTheFormatByContent)
{
  std::istringstream nmea("\xEF\xBB\xBF# a log\n\n$GPGGA,...\n");
  EXPECT_EQ(tnav::detect_observation_format(nmea), tnav::ObservationFormat::nmea);
  std::string first;
  std::getline(nmea, first);
  EXPECT_EQ(first, "\xEF\xBB\xBF# a log"); // put back at the start
  std::istringstream csv("time,kind,name,lat,lon,h,heading,pitch,range\n");
  EXPECT_EQ(tnav::detect_observation_format(csv), tnav::ObservationFormat::csv);
}

TEST(Nmea, DetectsALogAfterJsonBinaryOrTextByItsSentences)
{
  const std::string gga = nmea_sentence("GPGGA,100000.00,4500.0,N,12600.0,E,1,12,0.9,190.0,M,10.0,M,,");
  for (const std::string& head : {std::string("{\"class\":\"VERSION\",\"release\":\"3.22\"}\n"),
         std::string("\xb5\x62\x01\x07\x24\x00\xff\r\n"), std::string("Logging started\nPort: COM3\n")})
  {
    std::istringstream in(head + gga + "\r\n");
    EXPECT_EQ(tnav::detect_observation_format(in), tnav::ObservationFormat::nmea) << head;
    EXPECT_EQ(in.tellg(), 0); // put back at the start
  }
  // A CSV whose name holds a `$`, and a sentence whose checksum is wrong, are not logs.
  std::istringstream csv("time,kind,name,lat,lon,h,heading,pitch,range\n2026-12-14T10:00:00Z,target,$GPGGA,45,126,"
                         "200,30,1,100\n");
  EXPECT_EQ(tnav::detect_observation_format(csv), tnav::ObservationFormat::csv);
  std::string bad = gga;
  bad.back() = bad.back() == '0' ? '1' : '0';
  std::istringstream wrong("Logging started\n" + bad + "\n");
  EXPECT_EQ(tnav::detect_observation_format(wrong), tnav::ObservationFormat::csv);
}

TEST(Nmea, FeedDataSplitsLinesAcrossChunksAndSetDateGivesTheDate)
{
  const std::string text = "# x\r\n" + preamble() + nmea_sentence("PLTIT,HV,99.98,M,45.00,D,1.00,D,100.00,M") + "\r" +
                           second_epoch();
  for (std::size_t chunk : {1U, 2U, 3U, 7U, 1000U})
  {
    tnav::NmeaReader reader("chunks");
    std::size_t shots = 0;
    for (std::size_t at = 0; at < text.size(); at += chunk)
    {
      shots += reader.feed_data(std::string_view(text).substr(at, chunk)).size();
    }
    shots += reader.finish().size();
    EXPECT_EQ(shots, 1U) << chunk;
    EXPECT_EQ(reader.counts().lines, 8U) << chunk; // a comment, 4 + 1 + 2 sentences
    EXPECT_EQ(reader.counts().sentences, 7U) << chunk;
  }
  // Without its RMC, the stream's date comes from set_date.
  std::string no_rmc = text;
  no_rmc.erase(no_rmc.find("$GPRMC"), no_rmc.find('\n', no_rmc.find("$GPRMC")) + 1 - no_rmc.find("$GPRMC"));
  tnav::NmeaReader reader("dated");
  reader.set_date(std::chrono::year_month_day{std::chrono::year{2026}, std::chrono::month{12}, std::chrono::day{14}});
  std::vector<tnav::NmeaShot> shots = reader.feed_data(no_rmc);
  for (auto& s : reader.finish())
  {
    shots.push_back(std::move(s));
  }
  ASSERT_EQ(shots.size(), 1U);
  EXPECT_DOUBLE_EQ(shots[0].sighting.observation.time, 1797242400.0);
  EXPECT_THROW((void)tnav::parse_date("2026-02-30", "--date"), tnav::ParseError);
}

TEST(NmeaSimulation, ReadsBackAgainstTruth)
{
  const tnav::NmeaSimulation sim = tnav::simulate_nmea_log();
  const auto log = read(sim.log);
  std::size_t expected_shots = 0;
  for (const auto& s : sim.shots)
  {
    expected_shots += s.rejected ? 0 : 1;
  }
  ASSERT_EQ(log.shots.size(), expected_shots);
  // The simulator's corrupt lines: a bad checksum, a cut line, a GSV and a line of noise.
  EXPECT_EQ(log.counts.bad_checksum + log.counts.malformed + log.counts.unknown + log.counts.noise, sim.corrupt_lines);
  EXPECT_EQ(log.counts.rejected, sim.shots.size() - expected_shots);
  std::size_t i = 0;
  for (const auto& truth : sim.shots)
  {
    if (truth.rejected)
    {
      continue;
    }
    const tnav::Sighting& s = log.shots[i++].sighting;
    EXPECT_EQ(s.name, truth.name);
    EXPECT_EQ(s.kind, truth.kind);
    EXPECT_NEAR(s.observation.time, truth.time, 1e-6);
    const tnav::Vector3 error = tnav::LocalFrame(truth.target).enu(tnav::locate(s.observation).geodetic);
    // Observer 0.28 m off, 0.3 deg of azimuth noise (5 m at 950 m), 0.15 % of range.
    EXPECT_LT(error.norm(), 0.3 + s.observation.range * (3 * 0.3 / 57.3 + 3 * 0.0015)) << s.name << " line " << s.line;
  }
  EXPECT_EQ(log.shots.front().sighting.kind, tnav::SightingKind::reference);
  EXPECT_EQ(log.shots.front().sighting.name, sim.reference.name);
}

TEST(NmeaSimulation, CsvRoundTrip)
{
  const auto log = read(tnav::simulate_nmea_log().log);
  std::ostringstream out;
  const auto sightings = log.sightings();
  tnav::write_observations_csv(out, sightings);
  std::istringstream in(out.str());
  const auto back = tnav::read_observations_csv(in, "obs.csv");
  ASSERT_EQ(back.size(), sightings.size());
  for (std::size_t i = 0; i < back.size(); ++i)
  {
    EXPECT_EQ(back[i].name, sightings[i].name);
    EXPECT_NEAR(back[i].observation.time, sightings[i].observation.time, 1e-3);
    EXPECT_NEAR(back[i].observation.observer.lat, sightings[i].observation.observer.lat, 1e-9);
    EXPECT_NEAR(back[i].observation.attitude.heading, sightings[i].observation.attitude.heading, 1e-6);
    EXPECT_NEAR(back[i].observation.range, sightings[i].observation.range, 1e-4);
  }
}

} // namespace

namespace
{

/// The lines of a file as the corpus writes them: ending at LF, CR or CR LF (split here, not by
/// the reader).
std::vector<std::string> split_lines(const std::string& bytes)
{
  std::vector<std::string> lines;
  std::string current;
  bool open = false;
  for (std::size_t i = 0; i < bytes.size(); ++i)
  {
    const char c = bytes[i];
    if (c == '\r' || c == '\n')
    {
      lines.push_back(current);
      current.clear();
      open = false;
      if (c == '\r' && i + 1 < bytes.size() && bytes[i + 1] == '\n')
      {
        ++i;
      }
      continue;
    }
    current += c;
    open = true;
  }
  if (open)
  {
    lines.push_back(current);
  }
  return lines;
}

std::string slurp(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

tnav::NmeaOptions corpus_options(const nlohmann::json& o)
{
  tnav::NmeaOptions options;
  if (o.contains("attitude") && o["attitude"] == "ins")
  {
    options.attitude_source = tnav::AttitudeSource::ins;
  }
  if (o.contains("date"))
  {
    options.date = tnav::parse_date(o["date"].get<std::string>(), "date");
  }
  options.refuse_dead_reckoning = o.value("refuse_dead_reckoning", false);
  return options;
}

/// The kinds a line holds, in the corpus's order (tests/data/nmea/make_corpus.py).
std::string verdict(const tnav::NmeaCounts& before, const tnav::NmeaCounts& after, std::size_t rejected)
{
  const std::pair<const char*, std::size_t> kinds[] = {{"noise", after.noise - before.noise},
    {"ok", after.sentences - before.sentences}, {"unknown", after.unknown - before.unknown},
    {"checksum", after.bad_checksum - before.bad_checksum}, {"malformed", after.malformed - before.malformed},
    {"rejected", rejected}};
  std::string out;
  for (const auto& [kind, n] : kinds)
  {
    if (n > 0)
    {
      out += (out.empty() ? "" : " ") + std::string(kind) + (n > 1 ? "*" + std::to_string(n) : "");
    }
  }
  return out.empty() ? "blank" : out;
}

nlohmann::json corpus()
{
  std::ifstream in(std::filesystem::path(TNAV_NMEA_CORPUS) / "corpus.json");
  return nlohmann::json::parse(in);
}

TEST(NmeaCorpus, HasEveryClass)
{
  const nlohmann::json c = corpus();
  ASSERT_GE(c["logs"].size(), 30U);
  std::size_t lines = 0;
  for (const auto& log : c["logs"])
  {
    lines += log["lines"].get<std::size_t>();
  }
  EXPECT_GT(lines, 400U);
}

TEST(NmeaCorpus, EveryLineHasItsVerdict)
{
  std::size_t checked = 0;
  const nlohmann::json all = corpus();
  for (const auto& log : all["logs"])
  {
    const std::string name = log["log"];
    SCOPED_TRACE(name);
    const std::string bytes = slurp(std::filesystem::path(TNAV_NMEA_CORPUS) / name);
    const std::vector<std::string> lines = split_lines(bytes);
    const auto& verdicts = log["verdicts"];
    ASSERT_EQ(lines.size(), verdicts.size());
    const tnav::NmeaOptions options = corpus_options(log["options"]);
    tnav::NmeaReader reader(name, options);
    std::vector<tnav::NmeaCounts> after;
    std::vector<tnav::NmeaCounts> before;
    for (const std::string& line : lines)
    {
      before.push_back(reader.counts());
      (void)reader.feed(line);
      after.push_back(reader.counts());
    }
    (void)reader.finish();
    std::vector<std::size_t> rejected(lines.size() + 1, 0);
    for (const tnav::NmeaIssue& issue : reader.issues())
    {
      ASSERT_LE(issue.line, lines.size());
      rejected[issue.line] += issue.kind == tnav::NmeaIssueKind::rejected ? 1 : 0;
    }
    for (std::size_t i = 0; i < lines.size(); ++i)
    {
      EXPECT_EQ(verdict(before[i], after[i], rejected[i + 1]), verdicts[i].get<std::string>())
        << name << ":" << i + 1 << ": " << lines[i];
      ++checked;
    }
    // The whole file in one piece: the reader's own line splitting gives the same counts.
    std::istringstream in(bytes);
    const tnav::NmeaLog whole = tnav::read_nmea_log(in, name, options);
    const auto& expected = log["counts"];
    EXPECT_EQ(whole.counts.lines, lines.size());
    EXPECT_EQ(whole.counts.sentences, expected["sentences"].get<std::size_t>());
    EXPECT_EQ(whole.counts.shots, expected["shots"].get<std::size_t>());
    EXPECT_EQ(whole.counts.bad_checksum, expected["bad_checksum"].get<std::size_t>());
    EXPECT_EQ(whole.counts.malformed, expected["malformed"].get<std::size_t>());
    EXPECT_EQ(whole.counts.unknown, expected["unknown"].get<std::size_t>());
    EXPECT_EQ(whole.counts.rejected, expected["rejected"].get<std::size_t>());
    EXPECT_EQ(whole.counts.noise, expected["noise"].get<std::size_t>());
    EXPECT_EQ(whole.counts.sentences, reader.counts().sentences);
    EXPECT_EQ(whole.counts.rejected, reader.counts().rejected);
  }
  EXPECT_GT(checked, 400U);
}

TEST(NmeaCorpus, EveryShotAsWritten)
{
  std::size_t checked = 0;
  const nlohmann::json all = corpus();
  for (const auto& log : all["logs"])
  {
    const std::string name = log["log"];
    SCOPED_TRACE(name);
    std::istringstream in(slurp(std::filesystem::path(TNAV_NMEA_CORPUS) / name));
    const tnav::NmeaLog read = tnav::read_nmea_log(in, name, corpus_options(log["options"]));
    const auto& shots = log["shots"];
    ASSERT_EQ(read.shots.size(), shots.size());
    for (std::size_t i = 0; i < shots.size(); ++i)
    {
      const auto& truth = shots[i];
      const tnav::NmeaShot& shot = read.shots[i];
      const tnav::Observation& o = shot.sighting.observation;
      EXPECT_EQ(shot.sighting.line, truth["line"].get<std::size_t>());
      EXPECT_EQ(shot.sighting.name, truth["name"].get<std::string>());
      EXPECT_NEAR(o.time, truth["time"].get<double>(), 1e-6);
      EXPECT_NEAR(o.observer.lat, truth["lat"].get<double>(), 1e-10);
      EXPECT_NEAR(o.observer.lon, truth["lon"].get<double>(), 1e-10);
      // An empty separation: EGM96 through PROJ against the grid read by the corpus's writer.
      EXPECT_NEAR(o.observer.h, truth["h"].get<double>(), 1e-4);
      EXPECT_NEAR(o.attitude.heading, truth["heading"].get<double>(), 1e-9);
      EXPECT_NEAR(o.attitude.pitch, truth["pitch"].get<double>(), 1e-9);
      EXPECT_NEAR(o.range, truth["range"].get<double>(), 1e-9);
      EXPECT_EQ(shot.fix_quality, truth["fix_quality"].get<int>());
      EXPECT_NEAR(shot.geoid_separation, truth["geoid_separation"].get<double>(), 1e-4);
      EXPECT_EQ(shot.separation_from_geoid, truth["separation_from_geoid"].get<bool>());
      ++checked;
    }
  }
  EXPECT_GT(checked, 60U);
}

} // namespace
