// One shot at a time, as tnav survey stores them: a few sightings checked against a large session
// by lookups refuse what reading the session refuses, the sessions' counts kept between calls, the
// shot's queries on indexes, undo and rename.

#include "project_testing.hpp"

#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace
{

using namespace tnav::storage::test_support;

// A few sightings against a large session are checked one lookup at a time in the indexes, many
// by reading the session once: the same refusals with the same messages either way. Each bad
// sighting comes first, alone (looked up) and followed by enough good ones that the session is read.
TEST_F(ProjectTest, LookupsAndReadingTheSessionRefuseAlike)
{
  Project p = Project::create(path("p.gpkg"));
  std::vector<tnav::Sighting> rows;
  for (std::size_t i = 0; i < 300; ++i)
  {
    rows.push_back(sighting("T" + std::to_string(i % 100), static_cast<double>(i), 100 + static_cast<double>(i), i + 2));
  }
  rows.push_back(sighting("R1", 200, 400, 400, tnav::SightingKind::reference));
  rows[7].observation.attitude.roll = -0.0;
  p.import(rows, references(), options());
  auto more = options();
  more.source = "more.csv";
  const std::vector<tnav::ReferencePoint> moved{{"R1", {44.9966, 125.9984, 203.6}, 0.05}};
  const std::vector<tnav::ReferencePoint> r2{{"R2", {44.99, 125.99, 200}, 0.1}};

  const auto both = [&](tnav::Sighting bad, const std::vector<tnav::ReferencePoint>& refs = {}) {
    std::vector<tnav::Sighting> alone{bad};
    std::vector<tnav::Sighting> padded{bad};
    for (std::size_t i = 0; i < 60; ++i)
    {
      padded.push_back(sighting("P" + std::to_string(i), 3.5 + static_cast<double>(i), 700, 1000 + i));
    }
    const std::string looked_up = error_of([&] { (void)p.import(alone, refs, more); });
    const std::string read = error_of([&] { (void)p.import(padded, refs, more); });
    EXPECT_EQ(looked_up, read);
    return looked_up;
  };
  // A repeat of the session's observation names its first one (obs.csv line 12), with a zero roll
  // for a negative zero one.
  tnav::Sighting again = rows[10];
  again.line = 5;
  EXPECT_NE(both(again).find("more.csv:5: the observation of 'T10'"), std::string::npos);
  EXPECT_NE(both(again).find("repeats obs.csv line 12 of session 's1'"), std::string::npos);
  tnav::Sighting zero = rows[7];
  zero.observation.attitude.roll = 0.0;
  EXPECT_NE(both(zero).find("repeats obs.csv line 9 "), std::string::npos);
  tnav::Sighting reference_again = rows.back();
  EXPECT_NE(both(reference_again).find("repeats obs.csv line 400 "), std::string::npos);
  // Names.
  EXPECT_NE(both(sighting("R1", 1, 2, 9)).find("'R1' is the name of a reference point"), std::string::npos);
  EXPECT_NE(both(sighting("R2", 1, 2, 9), r2).find("'R2' is the name of a reference point"), std::string::npos);
  EXPECT_NE(both(sighting("T3", 1, 2, 9, tnav::SightingKind::reference)).find("uses the name of a target"),
    std::string::npos);
  EXPECT_NE(both(sighting("R1", 5, 5, 9), moved).find("reference point 'R1' is already in session"), std::string::npos);
  EXPECT_EQ(p.session("s1").observations, 301) << "nothing was written";
  // The same values under another name, or at another time, are not a repeat; allowed duplicates go in.
  std::vector<tnav::Sighting> renamed{rows[10]};
  renamed[0].name = "T10b";
  EXPECT_EQ(p.import(renamed, {}, more).observations, 1);
  std::vector<tnav::Sighting> later{rows[10]};
  later[0].observation.time += 1e-3;
  EXPECT_EQ(p.import(later, {}, more).observations, 1);
  auto allow = more;
  allow.allow_duplicates = true;
  const std::vector<tnav::Sighting> one{rows[10]};
  EXPECT_EQ(p.import(one, {}, allow).observations, 1);
  EXPECT_EQ(p.session("s1").observations, 304);
  EXPECT_TRUE(p.check_integrity().ok);
}

// The sessions' counts are kept between calls, follow this Project's imports and removals, and are
// counted again when another connection has written.
TEST_F(ProjectTest, SessionCountsFollowEveryWrite)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(survey(), references(), options());
  const auto counts_are_true = [&](const std::string& where) {
    RawDb db(path("p.gpkg"));
    for (const auto& s : p.sessions())
    {
      const std::string id = std::to_string(s.id);
      EXPECT_EQ(s.observations, db.integer("SELECT count(*) FROM observations WHERE session_id = " + id)) << where;
      EXPECT_EQ(s.targets, db.integer("SELECT count(*) FROM targets WHERE session_id = " + id)) << where;
      EXPECT_EQ(s.references, db.integer("SELECT count(*) FROM reference_points WHERE session_id = " + id)) << where;
    }
  };
  counts_are_true("after an import");
  const std::vector<tnav::Sighting> one{sighting("T5", 5, 500, 9)};
  p.import(one, {}, options());
  counts_are_true("after a shot");
  p.import(one, {}, options("s2"));
  counts_are_true("after a new session");
  EXPECT_TRUE(p.remove_observation(*p.last_observation_id("s1")));
  counts_are_true("after removing a target");
  EXPECT_TRUE(p.remove_observation(*p.last_observation_id("s1"))); // the reference sighting
  counts_are_true("after removing a reference sighting");
  EXPECT_THROW(p.import(survey(), {}, options()), tnav::ParseError);
  counts_are_true("after a refused import");
  {
    Project other = Project::open(path("p.gpkg"));
    const std::vector<tnav::Sighting> two{sighting("T6", 6, 600, 10), sighting("T7", 7, 700, 11)};
    other.import(two, {}, options("s2"));
    EXPECT_TRUE(other.remove_observation(*other.last_observation_id("s1")));
  }
  counts_are_true("after another connection's writes");
  p.import({}, std::vector<tnav::ReferencePoint>{{"R9", {45, 126, 1}, 1}}, options("s2"));
  counts_are_true("after a reference point");
}

// The queries of a shot stored by the survey shell (import of one sighting, last_observation_id,
// target) are index lookups: their plans search an index, never scan a table or sort.
TEST_F(ProjectTest, ShotQueriesSearchIndexes)
{
  (void)Project::create(path("p.gpkg"));
  RawDb db(path("p.gpkg"));
  const auto expect_search = [&](const std::string& sql, const std::string& index) {
    const std::string plan = db.plan(sql);
    EXPECT_NE(plan.find(index), std::string::npos) << sql << "\n" << plan;
    std::istringstream lines(plan);
    for (std::string line; std::getline(lines, line);)
    {
      // A scan of a table, or a sort (SCAN CONSTANT ROW is the SELECT of two subqueries).
      EXPECT_TRUE(!line.starts_with("SCAN ") || line == "SCAN CONSTANT ROW") << sql << "\n" << plan;
      EXPECT_EQ(line.find("TEMP B-TREE"), std::string::npos) << sql << "\n" << plan;
    }
  };
  // import: the session, its ends, its reference points, the names and repeats of a sighting
  expect_search("SELECT id FROM sessions WHERE name = ?", "USING COVERING INDEX sqlite_autoindex_sessions_1");
  expect_search("SELECT (SELECT min(id) FROM observations WHERE session_id = ?1), "
                "(SELECT max(id) FROM observations WHERE session_id = ?1)",
    "USING COVERING INDEX observations_session (session_id=?)");
  expect_search("SELECT lat, lon, h, sigma_m FROM reference_points WHERE session_id = ? AND name = ?",
    "USING INDEX sqlite_autoindex_reference_points_1 (session_id=? AND name=?)");
  expect_search("SELECT 1 FROM observations WHERE session_id = ? AND kind = 'target' AND name = ? LIMIT 1",
    "USING INDEX observations_target_name (session_id=? AND name=?)");
  for (const std::string kind : {"target", "reference"})
  {
    expect_search("SELECT time, lat, lon, h, heading, pitch, roll, range, source, line FROM observations WHERE "
                  "session_id = ? AND kind = '" + kind + "' AND name = ? AND time = ? ORDER BY id",
      "USING INDEX observations_" + kind + "_name (session_id=? AND name=?)");
  }
  expect_search("SELECT coalesce(max(id), 0) + 1 FROM observations", "SEARCH observations");
  // last_observation_id and target(observation_id)
  expect_search("SELECT max(id) FROM observations WHERE session_id = ?",
    "USING COVERING INDEX observations_session (session_id=?)");
  expect_search("SELECT t.fid FROM shots t JOIN observations o ON o.id = t.observation_id "
                "WHERE t.observation_id = ? ORDER BY t.observation_id",
    "sqlite_autoindex_shots_1 (observation_id=?)");
  // The named target a shot changes: its shots, its old row and track, the session's last station.
  expect_search("SELECT t.fid FROM shots t JOIN observations o ON o.id = t.observation_id "
                "WHERE t.session_id = ? AND t.name = ? ORDER BY t.observation_id",
    "INDEX shots_session_name (session_id=? AND name=?)");
  expect_search("SELECT fid FROM targets WHERE session_id = ? AND name = ?",
    "sqlite_autoindex_targets_1 (session_id=? AND name=?)");
  expect_search("SELECT fid FROM tracks WHERE session_id = ? AND name = ?",
    "sqlite_autoindex_tracks_1 (session_id=? AND name=?)");
  expect_search("SELECT station, lat FROM stations WHERE session_id = ? ORDER BY station DESC LIMIT 1",
    "sqlite_autoindex_stations_1 (session_id=?)");
}

// tnav survey stores one shot at a time, undoes the last and relabels targets.
TEST_F(ProjectTest, ShotByShotUndoAndRename)
{
  Project p = Project::create(path("p.gpkg"));
  EXPECT_THROW((void)p.last_observation_id("s1"), tnav::storage::StorageError);
  const std::vector<tnav::ReferencePoint> refs = references();
  p.import({}, refs, options());
  EXPECT_FALSE(p.last_observation_id("s1").has_value());
  const std::vector<tnav::Sighting> shots = survey();
  for (const tnav::Sighting& s : shots)
  {
    p.import(std::span(&s, 1), {}, options());
  }
  const auto last = p.last_observation_id("s1");
  ASSERT_TRUE(last.has_value());
  ASSERT_EQ(p.targets("s1").size(), 2U);
  EXPECT_EQ(p.observations("s1").back().name, "R1");

  EXPECT_EQ(p.rename_target("s1", "T2", "house"), 1);
  EXPECT_EQ(p.targets("s1").back().name, "house");
  EXPECT_EQ(p.rename_target("s1", "nobody", "x"), 0);
  EXPECT_NE(error_of([&] { p.rename_target("s1", "house", "R1"); }).find("reference point"), std::string::npos);
  EXPECT_NE(error_of([&] { p.rename_target("s1", "house", "T1"); }).find("already has"), std::string::npos);
  EXPECT_NE(error_of([&] { p.rename_target("s1", "house", ""); }).find("empty"), std::string::npos);

  EXPECT_TRUE(p.remove_observation(*last));   // the reference sighting
  EXPECT_FALSE(p.remove_observation(*last));
  const auto previous = p.last_observation_id("s1");
  ASSERT_TRUE(previous.has_value());
  EXPECT_LT(*previous, *last);
  EXPECT_TRUE(p.remove_observation(*previous)); // the target 'house'
  ASSERT_EQ(p.targets("s1").size(), 1U);
  EXPECT_EQ(p.targets("s1").front().name, "T1");
  EXPECT_EQ(p.observations("s1").size(), 1U);
  EXPECT_TRUE(p.check_integrity().ok);
  RawDb db(path("p.gpkg"));
  EXPECT_EQ(db.integer("SELECT count(*) FROM observer_positions"), 1);
  EXPECT_EQ(db.text("PRAGMA integrity_check"), "ok");
}

// An import estimates the names it shoots several times, and never before in the session, from
// the shots it derived (without reading them back), and writes each shot with its residual: the
// targets layer, the tracks and the shots' residuals and flags are those the whole session's
// refresh makes from the stored rows (recompute_targets), to the last bit. A static target shot
// with a blunder, a moving one from two set-ups, a name shot once, reported sigmas on some shots,
// then a second import adding to a name of the first and a new name.
TEST_F(ProjectTest, AnImportEstimatesItsNewNamesAsTheRefreshDoes)
{
  Project p = Project::create(path("p.gpkg"));
  std::vector<tnav::Sighting> rows;
  std::vector<tnav::ShotSigma> reported;
  std::size_t line = 2;
  const auto add = [&](const std::string& name, double heading, double range, tnav::Geodetic observer) {
    rows.push_back(sighting(name, heading, range, line++));
    rows.back().observation.observer = observer;
    reported.push_back({});
  };
  const tnav::Geodetic west{45, 126, 200};
  const tnav::Geodetic east{45, 126.004, 201}; // 315 m away: another set-up
  for (int k = 0; k < 3; ++k)
  {
    add("M", 30 + 0.001 * k, 1000, west);
    add("V", 100 + 1.5 * k, 600 + 20 * k, west); // 15 m/s across the line of sight
  }
  for (int k = 3; k < 12; ++k)
  {
    add("V", 100 + 1.5 * k, 600 + 20 * k, east);
  }
  add("M", 38.2, 1000, west); // 5 deg off: a blunder (one among five)
  add("M", 30.0005, 1000.01, west);
  add("S", 200, 400, east);
  reported[1].heading = 0.02;
  reported[2].up = 0.05;
  rows.push_back(sighting("R1", 200, 400, line++, tnav::SightingKind::reference));
  reported.push_back({});
  auto first = options();
  first.reported = reported;
  p.import(rows, references(), first);

  RawDb db(path("p.gpkg"));
  const auto layers = [&] {
    return db.text("SELECT group_concat(r, ';') FROM (SELECT name || '|' || motion || '|' || shots || '|' || used || "
                   "'|' || first_time || '|' || last_time || '|' || printf('%!.17g|%!.17g|%!.17g|%!.17g|%!.17g|%!.17g',"
                   " lat, lon, h, e, n, u) || '|' || printf('%!.17g|%!.17g|%!.17g', ce90, le90, sep) || '|' || "
                   "calibrated || '|' || printf('%!.17g|%d|%!.17g', chi_square, dof, chi_square_limit) || '|' || "
                   "hex(geom) AS r FROM targets ORDER BY name)") +
           "\n" +
           db.text("SELECT group_concat(r, ';') FROM (SELECT fid || '|' || coalesce(printf('%!.17g', residual_m), '-') "
                   "|| '|' || coalesce(printf('%!.17g', test), '-') || '|' || coalesce(flag, '-') || '|' || station AS r "
                   "FROM shots ORDER BY fid)") +
           "\n" +
           db.text("SELECT group_concat(r, ';') FROM (SELECT name || '|' || shots || '|' || gated || '|' || "
                   "printf('%!.17g|%!.17g|%!.17g', mean_speed, max_speed, last_speed) || '|' || hex(geom) AS r FROM "
                   "tracks ORDER BY name)");
  };
  const std::string imported = layers();
  EXPECT_EQ(db.text("SELECT motion || used || '/' || shots FROM targets WHERE name = 'M'"), "static4/5");
  EXPECT_EQ(db.text("SELECT flag FROM shots WHERE name = 'M' AND residual_m > 50"), "blunder");
  EXPECT_EQ(db.text("SELECT motion || shots FROM targets WHERE name = 'V'"), "moving12");
  EXPECT_EQ(db.integer("SELECT count(*) FROM tracks WHERE name = 'V'"), 1);
  EXPECT_EQ(db.integer("SELECT count(DISTINCT station) FROM shots WHERE name = 'V'"), 2);
  EXPECT_EQ(db.text("SELECT coalesce(flag, '-') || coalesce(residual_m, '-') FROM shots WHERE name = 'S'"), "--");
  p.recompute_targets("s1");
  EXPECT_EQ(layers(), imported);

  // Into the same session: a name it had (refreshed from the stored rows) and a new one.
  std::vector<tnav::Sighting> more;
  for (int k = 0; k < 3; ++k)
  {
    more.push_back(sighting("M", 30.0002 + 0.0001 * k, 1000.005, 100 + static_cast<std::size_t>(k)));
    more.push_back(sighting("N", 300 - 0.0005 * k, 700, 200 + static_cast<std::size_t>(k)));
  }
  auto second = options();
  second.source = "more.csv";
  second.allow_duplicates = true;
  p.import(more, {}, second);
  const std::string added = layers();
  EXPECT_EQ(db.text("SELECT shots FROM targets WHERE name = 'M'"), "8");
  EXPECT_EQ(db.text("SELECT motion || shots FROM targets WHERE name = 'N'"), "static3");
  p.recompute_targets("s1");
  EXPECT_EQ(layers(), added);
  EXPECT_EQ(db.text("PRAGMA integrity_check"), "ok");
}

} // namespace
