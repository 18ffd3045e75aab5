// The CSV readers: formats of docs/user-guide.md, and messages that name file, line, column, value.

#include <tnav/core/error.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/time.hpp>

#include <gtest/gtest.h>

#include <sstream>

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
  return "(no error)";
}

std::vector<tnav::Sighting> read(const std::string& text)
{
  std::istringstream in(text);
  return tnav::read_observations_csv(in, "obs.csv");
}

TEST(ObservationsCsv, ColumnsInAnyOrder)
{
  const auto rows = read("name,kind,range,pitch,heading,h,lon,lat,time,notes\n"
                         "T1,target,812.5,-2.5,30,200,126,45,2026-12-14T10:00:00.250Z,first\n"
                         "\n"
                         "# a comment\n"
                         "\"R, north\",reference,400,1,0,200,126,45,12.5,\n");
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0].name, "T1");
  EXPECT_EQ(rows[0].kind, tnav::SightingKind::target);
  EXPECT_EQ(rows[0].observation.range, 812.5);
  EXPECT_EQ(rows[0].observation.attitude.pitch, -2.5);
  EXPECT_EQ(rows[0].observation.observer.lat, 45);
  EXPECT_EQ(rows[0].line, 2U);
  EXPECT_EQ(rows[1].name, "R, north");
  EXPECT_EQ(rows[1].kind, tnav::SightingKind::reference);
  EXPECT_EQ(rows[1].observation.time, 12.5);
  EXPECT_EQ(rows[1].line, 5U);
}

TEST(ObservationsCsv, ErrorsNameFileLineColumnValue)
{
  const std::string header = "time,kind,name,lat,lon,h,heading,pitch,roll,range\n";
  EXPECT_EQ(error_of([&] { (void)read(header + "0,target,T,45,126,0,30,95,0,100\n"); }),
    "obs.csv:2: column pitch: '95' is out of range (expected degrees in [-90, 90])");
  EXPECT_EQ(error_of([&] { (void)read(header + "0,target,T,45,126,0,30,2,0,100\n0,target,T,45,126,0,30,2,0,-1\n"); }),
    "obs.csv:3: column range: '-1' is out of range (expected a distance in metres > 0)");
  EXPECT_EQ(error_of([&] { (void)read(header + "0,target,T,45,126,0,abc,2,0,100\n"); }),
    "obs.csv:2: column heading: 'abc' is not a number (expected a finite decimal number)");
  EXPECT_EQ(error_of([&] { (void)read(header + "0,tree,T,45,126,0,30,2,0,100\n"); }),
    "obs.csv:2: column kind: 'tree' is not a kind (expected target or reference)");
  EXPECT_EQ(error_of([&] { (void)read(header + "yesterday,target,T,45,126,0,30,2,0,100\n"); }),
    "obs.csv:2: column time: 'yesterday' is not a time (expected ISO 8601 UTC such as 2026-12-14T10:00:00.250Z, "
    "or seconds)");
  EXPECT_EQ(error_of([&] { (void)read(header + "0,target,T,45,126,0,30,2,100\n"); }),
    "obs.csv:2: 9 fields, but the header has 10 columns");
  EXPECT_EQ(error_of([&] { (void)read("time,kind,name,lat,lon,h,heading,pitch\n"); }),
    "obs.csv:1: missing column 'range' (expected a header row with time, kind, name, lat, lon, h, heading, "
    "pitch, range and optionally roll, motion, station)");
  EXPECT_EQ(error_of([&] { (void)read(""); }),
    "obs.csv: the file is empty (expected a header row: time, kind, name, lat, lon, h, heading, pitch, range)");
  EXPECT_EQ(error_of([] { (void)tnav::read_observations_csv(std::filesystem::path("/nonexistent/obs.csv")); }),
    "/nonexistent/obs.csv: cannot open the file for reading");
}

TEST(ReferencesCsv, OptionalSigmaAndUniqueNames)
{
  std::istringstream in("name,lat,lon,h,sigma\nR1,45.001,126,210,0.02\nR2,45,126.002,205,\n");
  const auto refs = tnav::read_references_csv(in, "ref.csv");
  ASSERT_EQ(refs.size(), 2U);
  EXPECT_EQ(refs[0].sigma, 0.02);
  EXPECT_EQ(refs[1].sigma, 0.05);
  std::istringstream dup("name,lat,lon,h\nR1,45,126,0\nR1,46,126,0\n");
  EXPECT_EQ(error_of([&] { (void)tnav::read_references_csv(dup, "ref.csv"); }),
    "ref.csv:3: column name: reference point 'R1' is listed twice (expected unique names)");
}

TEST(Time, Iso8601)
{
  // 2026-12-14 is day 20 801 since 1970-01-01.
  EXPECT_DOUBLE_EQ(tnav::parse_time("2026-12-14T10:00:00.250Z", "time"), 20801 * 86400.0 + 36000.25);
  EXPECT_DOUBLE_EQ(tnav::parse_time("2026-12-14T12:00:00.250+02:00", "time"), 20801 * 86400.0 + 36000.25);
  EXPECT_DOUBLE_EQ(tnav::parse_time("1970-01-01T00:00:00Z", "time"), 0);
  EXPECT_DOUBLE_EQ(tnav::parse_time("1234.5", "time"), 1234.5);
  EXPECT_EQ(tnav::format_time_iso8601(20801 * 86400.0 + 36000.25), "2026-12-14T10:00:00.250Z");
  EXPECT_EQ(tnav::format_time_iso8601(-0.5), "1969-12-31T23:59:59.500Z");
  for (const char* bad : {"2026-02-30T00:00:00Z", "2026-12-14T25:00:00Z", "2026-12-14T10:00:00.Z", "2026-12-14T10:00:00X"})
  {
    EXPECT_THROW((void)tnav::parse_time(bad, "time"), tnav::ParseError) << bad;
  }
}

} // namespace
