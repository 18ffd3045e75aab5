// Project::read_tables and write_tables: the rows `tnav push` sends and `tnav pull` writes back.

#include "project_testing.hpp"

#include <tnav/storage/merge.hpp>

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tnav::storage::test_support
{
namespace
{

using Rows = std::map<std::string, std::vector<std::vector<std::optional<std::string>>>>;

constexpr std::array<std::string_view, 10> kTables = {"sessions", "calibrations", "observations", "deletions",
  "reference_points", "observer_positions", "shots", "targets", "tracks", "stations"};

Rows read_all(const Project& p)
{
  Rows rows;
  std::string table;
  p.read_tables(
    kTables, [&](std::string_view t, std::span<const Project::Column>) { table = t; },
    [&](std::span<const std::optional<std::string>> v) { rows[table].emplace_back(v.begin(), v.end()); });
  return rows;
}

class Tables : public ProjectTest
{
};

TEST_F(Tables, WrittenBackTheyReadTheSame)
{
  Project a = Project::create(path("a.gpkg"));
  a.import(survey(), references(), options());
  // A moving target (a track's LineString Z), a calibration and a deletion.
  std::vector<Sighting> moving;
  for (int i = 0; i < 5; ++i)
  {
    Sighting s = sighting("truck", 40 + i, 500 + 10 * i, 10 + static_cast<std::size_t>(i));
    s.observation.time = 1000 + 5 * i;
    s.motion = Motion::moving;
    moving.push_back(s);
  }
  a.import(moving, {}, options());
  Calibration cal;
  cal.heading_bias = 0.1;
  cal.pitch_bias = 0.05;
  cal.range_scale = 1.001;
  cal.observer_offset_enu = Vector3(0.1, 0.2, 0.0);
  (void)a.store_calibration("s1", "exact", cal, 0.3, "{}");
  (void)a.set_deleted(*a.last_observation_id("s1"), true, "a note");
  const Rows want = read_all(a);
  ASSERT_FALSE(want.at("tracks").empty());
  ASSERT_EQ(want.at("deletions").size(), 1u);

  Project b = Project::create(path("b.gpkg"));
  b.write_tables(kTables, [&](std::string_view table, std::span<const Project::Column> columns,
                            const Project::RowSink& row) {
    EXPECT_EQ(columns.size(), want.at(std::string(table)).front().size()) << table;
    for (const auto& r : want.at(std::string(table)))
    {
      row(r);
    }
  });
  EXPECT_EQ(read_all(b), want);
  EXPECT_TRUE(b.check_integrity().ok);
  // What a merge copies of the session is the same.
  EXPECT_EQ(fingerprint(b.record("s1")), fingerprint(a.record("s1")));
  EXPECT_EQ(b.record("s1").calibrations.size(), 1u);
  EXPECT_EQ(b.record("s1").deletions.size(), 1u);
}

TEST_F(Tables, AValueOfTheWrongTypeWritesNothing)
{
  Project a = Project::create(path("a.gpkg"));
  const std::string message = error_of([&] {
    a.write_tables(std::array<std::string_view, 1>{"sessions"},
      [](std::string_view, std::span<const Project::Column> columns, const Project::RowSink& row) {
        std::vector<std::optional<std::string>> values(columns.size());
        for (std::size_t i = 0; i < columns.size(); ++i)
        {
          values[i] = columns[i].name == "name" ? "s1" : columns[i].name == "created" ? "2026-12-16T00:00:00Z" : "1";
        }
        row(values);
        values[0] = "2";
        values[1] = "s2";
        values[2] = "2026-12-16T00:00:00Z";
        values[3] = "north"; // origin_lat
        row(values);
      });
  });
  EXPECT_NE(message.find("origin_lat"), std::string::npos) << message;
  EXPECT_NE(message.find("'north'"), std::string::npos) << message;
  EXPECT_NE(message.find("a number"), std::string::npos) << message;
  EXPECT_TRUE(a.sessions().empty());
}

} // namespace
} // namespace tnav::storage::test_support
