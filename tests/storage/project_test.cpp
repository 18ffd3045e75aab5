// The project file: GeoPackage header and tables, import (atomic, duplicates, names), calibration
// storage and recomputation, GDAL's edits. Each test works in its own temporary directory.
// Migrations are in migration_test.cpp, the survey shell's shot by shot in survey_test.cpp.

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

TEST_F(ProjectTest, NewFileIsAGeoPackage13)
{
  {
    const Project p = Project::create(path("p.gpkg"));
    EXPECT_EQ(p.schema_version(), tnav::storage::kSchemaVersion);
  }
  RawDb db(path("p.gpkg"));
  EXPECT_EQ(db.integer("PRAGMA application_id"), 0x47504B47);
  EXPECT_EQ(db.integer("PRAGMA user_version"), 10300);
  EXPECT_EQ(db.text("PRAGMA journal_mode"), "delete");
  EXPECT_EQ(db.text("SELECT value FROM app_meta WHERE key = 'schema_version'"),
    std::to_string(tnav::storage::kSchemaVersion));
  EXPECT_EQ(db.integer("SELECT count(*) FROM gpkg_geometry_columns WHERE geometry_type_name = 'POINT' AND "
                       "srs_id = 4979 AND z = 1 AND m = 0"),
    5); // targets, shots, stations, reference_points, observer_positions
  EXPECT_EQ(db.integer("SELECT count(*) FROM gpkg_geometry_columns WHERE table_name = 'tracks' AND "
                       "geometry_type_name = 'LINESTRING' AND srs_id = 4979 AND z = 1 AND m = 0"),
    1);
  // sessions, observations, calibrations, app_meta, layer_styles, deletions
  EXPECT_EQ(db.integer("SELECT count(*) FROM gpkg_contents WHERE data_type = 'attributes' AND srs_id IS NULL"), 6);
  // An R-tree on every feature layer, as GDAL makes them.
  EXPECT_EQ(db.integer("SELECT count(*) FROM gpkg_extensions WHERE extension_name = 'gpkg_rtree_index'"), 6);
  EXPECT_EQ(db.integer("SELECT count(*) FROM sqlite_master WHERE type = 'trigger' AND name LIKE 'rtree%'"), 36);
  EXPECT_EQ(db.text("SELECT organization_coordsys_id FROM gpkg_spatial_ref_sys WHERE srs_id = 4979"), "4979");
  EXPECT_NE(db.text("SELECT definition_12_063 FROM gpkg_spatial_ref_sys WHERE srs_id = 4979").find("CS[ellipsoidal,3]"),
    std::string::npos);
  EXPECT_FALSE(fs::exists(path("p.gpkg-journal")));
  EXPECT_FALSE(fs::exists(path("p.gpkg-wal")));
}

TEST_F(ProjectTest, CreateRefusesAnExistingFile)
{
  std::ofstream(path("p.gpkg")) << "precious";
  EXPECT_NE(error_of([&] { (void)Project::create(path("p.gpkg")); }).find("already exists"), std::string::npos);
  std::ifstream in(path("p.gpkg"));
  std::string text;
  in >> text;
  EXPECT_EQ(text, "precious");
}

TEST_F(ProjectTest, ImportStoresRawObservationsAndPositionedTargets)
{
  Project p = Project::create(path("p.gpkg"));
  const auto rows = survey();
  const auto r = p.import(rows, references(), options());
  EXPECT_TRUE(r.created_session);
  EXPECT_EQ(r.observations, 3);
  EXPECT_EQ(r.targets, 2);
  EXPECT_EQ(r.references, 1);

  const auto targets = p.targets(std::string("s1"));
  ASSERT_EQ(targets.size(), 2U);
  const tnav::LocalFrame frame(rows[0].observation.observer);
  for (std::size_t i = 0; i < 2; ++i)
  {
    const tnav::TargetFix f = tnav::locate(rows[i].observation);
    EXPECT_EQ(targets[i].name, rows[i].name);
    expect_same_position(targets[i].position, f.geodetic);
    EXPECT_LT((targets[i].enu - frame.enu_from_ecef(f.ecef)).norm(), 1e-9);
    EXPECT_EQ(targets[i].observation, rows[i].observation);
    EXPECT_FALSE(targets[i].calibrated);
    const tnav::Accuracy a = tnav::accuracy(tnav::target_covariance(rows[i].observation, tnav::SensorModel::paper()));
    ASSERT_TRUE(targets[i].ce90 && targets[i].le90 && targets[i].sep);
    // The batch covariance agrees with target_covariance to a relative 1e-12.
    EXPECT_NEAR(*targets[i].ce90, a.ce90, 1e-9 * a.ce90);
    EXPECT_NEAR(*targets[i].le90, a.le90, 1e-9 * a.le90);
    EXPECT_NEAR(*targets[i].sep, a.sep50, 1e-9 * a.sep50);
  }
  const auto sessions = p.sessions();
  ASSERT_EQ(sessions.size(), 1U);
  EXPECT_EQ(sessions[0].name, "s1");
  EXPECT_EQ(sessions[0].targets, 2);
  EXPECT_EQ(sessions[0].observations, 3);
  EXPECT_EQ(sessions[0].references, 1);
  EXPECT_EQ(p.observations("s1").size(), 3U);
  EXPECT_TRUE(p.check_integrity().ok);

  // gpkg_contents keeps the extent of the geometries, as GDAL does.
  RawDb db(path("p.gpkg"));
  const double min_y = std::min(targets[0].position.lat, targets[1].position.lat);
  const double max_x = std::max(targets[0].position.lon, targets[1].position.lon);
  EXPECT_EQ(db.real("SELECT min_y FROM gpkg_contents WHERE table_name = 'targets'"), min_y);
  EXPECT_EQ(db.real("SELECT max_x FROM gpkg_contents WHERE table_name = 'targets'"), max_x);
  EXPECT_EQ(db.text("SELECT length(last_change) FROM gpkg_contents WHERE table_name = 'targets'"), "24");
}

TEST_F(ProjectTest, ImportsGrowTheExtentsToWhatAScanGives)
{
  // An import updates the extents from the rows it adds, without a scan: after several imports
  // (one of them a second session far away) they equal the bounds a scan of the geometries gives.
  Project p = Project::create(path("p.gpkg"));
  p.import(survey(), references(), options());
  std::vector<tnav::Sighting> far{sighting("F1", 10, 700, 2), sighting("F2", 250, 900, 3)};
  for (auto& s : far)
  {
    s.observation.observer = {-33.8, 151.2, 20};
  }
  p.import(far, {}, options("s2"));
  const std::vector<tnav::Sighting> late{sighting("T3", 300, 1500, 7)};
  p.import(late, {}, options());
  RawDb db(path("p.gpkg"));
  // The scan reads each layer's lon and lat columns (RawDb has no ST_* functions); they hold the
  // geometries' x and y.
  const std::vector<std::pair<std::string, std::string>> bounds{
    {"min_x", "min(lon)"}, {"max_x", "max(lon)"}, {"min_y", "min(lat)"}, {"max_y", "max(lat)"}};
  for (const std::string table : {"targets", "observer_positions", "reference_points"})
  {
    for (const auto& [column, scan] : bounds)
    {
      EXPECT_EQ(db.real("SELECT " + column + " FROM gpkg_contents WHERE table_name = '" + table + "'"),
        db.real("SELECT " + scan + " FROM " + table))
        << table << ' ' << column;
    }
  }
}

TEST_F(ProjectTest, ABadRowImportsNothing)
{
  Project p = Project::create(path("p.gpkg"));
  auto rows = survey();
  rows.push_back(sighting("R1", 10, 100, 9)); // a target named like a reference point
  const std::string message = error_of([&] { p.import(rows, references(), options()); });
  EXPECT_NE(message.find("obs.csv:9"), std::string::npos) << message;
  EXPECT_NE(message.find("'R1'"), std::string::npos) << message;
  EXPECT_TRUE(p.sessions().empty());
  RawDb db(path("p.gpkg"));
  EXPECT_EQ(db.integer("SELECT count(*) FROM observations"), 0);
  EXPECT_EQ(db.integer("SELECT count(*) FROM reference_points"), 0);
}

TEST_F(ProjectTest, ANonFiniteObservationIsRefusedWithItsLine)
{
  Project p = Project::create(path("p.gpkg"));
  auto rows = survey();
  rows[1].observation.range = std::numeric_limits<double>::infinity();
  const std::string message = error_of([&] { p.import(rows, {}, options()); });
  EXPECT_NE(message.find("obs.csv:3: column range"), std::string::npos) << message;
  EXPECT_TRUE(p.sessions().empty());
}

TEST_F(ProjectTest, DuplicatesAreRefusedUnlessAllowed)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(survey(), references(), options());
  const std::string message = error_of([&] { p.import(survey(), references(), options()); });
  EXPECT_NE(message.find("repeats obs.csv line 2"), std::string::npos) << message;
  EXPECT_EQ(p.session("s1").observations, 3);

  auto twice = survey();
  twice.push_back(twice[0]);
  twice.back().line = 7;
  EXPECT_NE(error_of([&] { p.import(twice, {}, options("s2")); }).find("obs.csv:7"), std::string::npos);

  auto allow = options();
  allow.allow_duplicates = true;
  p.import(survey(), references(), allow);
  EXPECT_EQ(p.session("s1").observations, 6);
  // The same observations in another session are not duplicates.
  p.import(survey(), references(), options("s3"));
  EXPECT_EQ(p.session("s3").observations, 3);
}

// Many sightings, some repeated: the error names the first line (in input order) that repeats an
// earlier observation, and the first observation it repeats; a zero and a negative zero are the
// same value; the session's own repeats (imported with --allow-duplicates) are not this input's.
TEST_F(ProjectTest, ADuplicateNamesTheFirstRepeatAndTheFirstItRepeats)
{
  Project p = Project::create(path("p.gpkg"));
  std::vector<tnav::Sighting> many;
  for (std::size_t i = 0; i < 5000; ++i)
  {
    const auto x = static_cast<double>(i);
    many.push_back(sighting("T" + std::to_string(i), static_cast<double>(i % 360), 100 + x, i + 2));
  }
  auto repeated = many;
  repeated.push_back(many[4000]); // line 5002 repeats line 4002 ...
  repeated.back().line = 5002;
  repeated.push_back(many[10]); // ... and line 5003 repeats line 12: 5002 comes first
  repeated.back().line = 5003;
  repeated.push_back(many[10]);
  repeated.back().line = 5004;
  EXPECT_NE(error_of([&] { p.import(repeated, {}, options()); }).find("obs.csv:5002: the observation of 'T4000'"),
    std::string::npos);
  EXPECT_NE(error_of([&] { p.import(repeated, {}, options()); }).find("repeats obs.csv line 4002 "), std::string::npos);

  auto zero = many;
  zero[7].observation.attitude.roll = -0.0;
  zero.push_back(many[7]); // roll +0
  zero.back().line = 6000;
  EXPECT_NE(error_of([&] { p.import(zero, {}, options()); }).find("obs.csv:6000: the observation of 'T7'"),
    std::string::npos);

  auto allow = options();
  allow.allow_duplicates = true;
  p.import(repeated, {}, allow);
  EXPECT_EQ(p.session("s1").observations, 5003);
  auto more = options();
  more.source = "more.csv";
  std::vector<tnav::Sighting> fresh{sighting("U1", 1, 7000, 7000)};
  EXPECT_EQ(p.import(fresh, {}, more).observations, 1);
  std::vector<tnav::Sighting> again{sighting("U2", 2, 7001, 7001), many[10]};
  again.back().line = 3;
  EXPECT_NE(error_of([&] { p.import(again, {}, more); }).find("more.csv:3: the observation of 'T10'"),
    std::string::npos);
  EXPECT_NE(error_of([&] { p.import(again, {}, more); }).find("repeats obs.csv line 12 "), std::string::npos);
  EXPECT_EQ(p.session("s1").observations, 5004);
}

TEST_F(ProjectTest, NamesAreBoundNotSpliced)
{
  Project p = Project::create(path("p.gpkg"));
  const std::string evil = "x'); DROP TABLE targets;--";
  std::vector<tnav::Sighting> rows{sighting(evil, 10, 100, 2)};
  p.import(rows, {}, options(evil + "\""));
  const auto targets = p.targets(evil + "\"");
  ASSERT_EQ(targets.size(), 1U);
  EXPECT_EQ(targets[0].name, evil);
  EXPECT_EQ(targets[0].session, evil + "\"");
}

TEST_F(ProjectTest, ACalibrationIsStoredAndTheTargetsRecomputed)
{
  Project p = Project::create(path("p.gpkg"));
  const auto rows = survey();
  p.import(rows, references(), options());
  tnav::Calibration cal;
  cal.heading_bias = 0.25;
  cal.pitch_bias = -0.1;
  cal.range_scale = 1.001;
  cal.observer_offset_enu = tnav::Vector3(0.3, -0.2, 0.1);
  const std::string report = R"({"method":"paper","residual_rms_m":0.02})";
  const std::int64_t id = p.store_calibration("s1", "paper", cal, 0.02, report);

  const auto stored = p.active_calibration("s1");
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->id, id);
  EXPECT_EQ(stored->method, "paper");
  EXPECT_EQ(stored->report_json, report);
  EXPECT_EQ(stored->calibration.heading_bias, 0.25);
  EXPECT_EQ(stored->calibration.observer_offset_enu, cal.observer_offset_enu);
  EXPECT_EQ(stored->created.size(), 24U);
  EXPECT_EQ(p.session("s1").calibration, "paper");

  const auto targets = p.targets(std::string("s1"));
  for (std::size_t i = 0; i < 2; ++i)
  {
    const tnav::TargetFix f = tnav::locate(tnav::apply(cal, rows[i].observation));
    expect_same_position(targets[i].position, f.geodetic);
    EXPECT_TRUE(targets[i].calibrated);
    EXPECT_EQ(targets[i].calibration_id, id);
    EXPECT_EQ(targets[i].observation, rows[i].observation) << "raw observations are kept as measured";
  }
  const auto raw = p.targets(std::string("s1"), true);
  expect_same_position(raw[0].position, tnav::locate(rows[0].observation).geodetic);
  EXPECT_FALSE(raw[0].calibrated);

  // Later imports into the session are positioned with its calibration.
  std::vector<tnav::Sighting> more{sighting("T3", 300, 500, 5)};
  p.import(more, {}, options());
  expect_same_position(p.targets(std::string("s1")).back().position, tnav::locate(tnav::apply(cal, more[0].observation)).geodetic);

  p.remove_calibration("s1");
  EXPECT_FALSE(p.active_calibration("s1"));
  EXPECT_EQ(p.calibrations("s1").size(), 1U);
  const auto back = p.targets(std::string("s1"));
  expect_same_position(back[0].position, tnav::locate(rows[0].observation).geodetic);
  EXPECT_FALSE(back[0].calibrated);
  EXPECT_TRUE(p.check_integrity().ok);
}

TEST_F(ProjectTest, ImportWithoutUncertaintyLeavesTheFiguresToARecompute)
{
  Project p = Project::create(path("p.gpkg"));
  auto o = options();
  o.uncertainty = false;
  p.import(survey(), {}, o);
  EXPECT_FALSE(p.targets(std::string("s1"))[0].ce90);
  EXPECT_EQ(p.recompute_targets("s1"), 2);
  EXPECT_TRUE(p.targets(std::string("s1"))[0].ce90);
}

TEST_F(ProjectTest, RawObservationsAreImmutable)
{
  {
    Project p = Project::create(path("p.gpkg"));
    p.import(survey(), {}, options());
  }
  RawDb db(path("p.gpkg"), true);
  EXPECT_NE(db.exec("UPDATE observations SET range = 1"), SQLITE_OK);
  EXPECT_NE(db.error().find("immutable"), std::string::npos);
}

TEST_F(ProjectTest, TheSessionsSensorModelGivesTheFiguresAndACalibrationsModelReplacesIt)
{
  Project p = Project::create(path("p.gpkg"));
  tnav::SensorModel model;
  model.east.sigma = 0.05;
  model.north.sigma = 0.05;
  model.heading.bias = 0.5;
  model.pitch.bias = 0.2;
  model.range.constant.sigma = 0.02;
  auto o = options();
  o.sensor_model = model;
  const auto rows = survey();
  p.import(rows, references(), o);
  const auto s = p.session("s1");
  EXPECT_EQ(tnav::systematic_variances(s.sensor_model), tnav::systematic_variances(model));
  EXPECT_EQ(tnav::random_variances(s.sensor_model), tnav::random_variances(model));
  const auto figures = [&](const tnav::SensorModel& m, std::size_t i) {
    return tnav::target_figures(tnav::target_covariance(rows[i].observation, m));
  };
  auto targets = p.targets(std::string("s1"));
  for (std::size_t i = 0; i < 2; ++i)
  {
    EXPECT_NEAR(*targets[i].ce90, figures(model, i).ce90, 1e-9);
    EXPECT_NEAR(*targets[i].le90, figures(model, i).le90, 1e-9);
    EXPECT_NEAR(*targets[i].sep, figures(model, i).sep50, 1e-9);
  }
  // Another model for the same session is refused; none, or the same, is accepted.
  auto other = options();
  other.sensor_model = tnav::SensorModel::paper();
  const std::vector<tnav::Sighting> more{sighting("T9", 10, 500, 9)};
  EXPECT_NE(error_of([&] { (void)p.import(more, {}, other); }).find("another sensor model"), std::string::npos);
  EXPECT_EQ(p.import(more, {}, options()).targets, 1);

  // A calibration stored with its model: the targets' figures follow it.
  tnav::SensorModel after = model;
  after.heading.bias = 0.01;
  after.pitch.bias = 0.01;
  tnav::Calibration cal;
  cal.heading_bias = 0.4;
  const std::int64_t id = p.store_calibration("s1", "full", cal, 0.01, "{}", after);
  EXPECT_EQ(tnav::systematic_variances(*p.session("s1").calibrated_model), tnav::systematic_variances(after));
  targets = p.targets(std::string("s1"));
  for (std::size_t i = 0; i < 2; ++i)
  {
    EXPECT_EQ(targets[i].calibration_id, id);
    const tnav::Observation corrected = tnav::apply(cal, rows[i].observation);
    const auto f = tnav::target_figures(tnav::target_covariance(corrected, after));
    EXPECT_NEAR(*targets[i].ce90, f.ce90, 1e-9);
    EXPECT_NEAR(*targets[i].sep, f.sep50, 1e-9);
    EXPECT_LT(*targets[i].ce90, figures(model, i).ce90) << "the calibration removed most of the attitude error";
  }
  // Removing it goes back to the session's model.
  p.remove_calibration("s1");
  EXPECT_FALSE(p.session("s1").calibrated_model);
  EXPECT_NEAR(*p.targets(std::string("s1"))[0].ce90, figures(model, 0).ce90, 1e-9);
}

// An import of several thousand shots is computed in chunks on two threads: every target, across
// the chunks' edges and in the last partial chunk, is what the one-shot functions give, under the
// session's active calibration and with the sigmas some shots reported.
TEST_F(ProjectTest, AnImportInChunksGivesWhatTheOneShotFunctionsGive)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(survey(), references(), options());
  tnav::Calibration cal;
  cal.heading_bias = 0.2;
  cal.pitch_bias = 0.1;
  cal.range_scale = 1.0015;
  tnav::SensorModel model = tnav::SensorModel::paper();
  model.heading.sigma = 0.01; // what a calibration estimated: another model than the session's
  p.store_calibration("s1", "paper", cal, 0.02, "{}", model);

  std::vector<tnav::Sighting> rows;
  std::vector<tnav::ShotSigma> reported(5000);
  for (std::size_t i = 0; i < reported.size(); ++i)
  {
    const auto x = static_cast<double>(i);
    rows.push_back(sighting("C" + std::to_string(i), 0.07 * x, 50 + 0.4 * x, 10 + i));
    rows.back().observation.attitude.pitch = -5 + 0.002 * x;
    if (i % 997 == 0 || i == 2047 || i == 2048 || i == 4999)
    {
      reported[i].east = 0.3;
      reported[i].up = 0.8;
      reported[i].heading = 0.03;
    }
  }
  auto o = options();
  o.reported = reported;
  EXPECT_EQ(p.import(rows, {}, o).targets, 5000);

  const auto targets = p.targets(std::string("s1"));
  ASSERT_EQ(targets.size(), 5002U);
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    const tnav::storage::TargetRow& t = targets[i + 2];
    ASSERT_EQ(t.name, rows[i].name);
    const tnav::Observation corrected = tnav::apply(cal, rows[i].observation);
    expect_same_position(t.position, tnav::locate(corrected).geodetic);
    const auto f = tnav::target_figures(tnav::target_covariance(corrected, tnav::sensor_model_for(reported[i], model)));
    ASSERT_TRUE(t.ce90 && t.le90 && t.sep) << i;
    EXPECT_NEAR(*t.ce90, f.ce90, 1e-9 * f.ce90) << i;
    EXPECT_NEAR(*t.le90, f.le90, 1e-9 * f.le90) << i;
    EXPECT_NEAR(*t.sep, f.sep50, 1e-9 * f.sep50) << i;
    EXPECT_TRUE(t.calibrated);
  }
}

TEST_F(ProjectTest, ReportedSigmasGiveTheirShotsFiguresAtImportAndRecompute)
{
  tnav::SensorModel model = tnav::SensorModel::paper();
  model.heading.sigma = 0.05;
  const auto rows = survey();
  std::vector<tnav::ShotSigma> reported(rows.size());
  reported[0].east = 0.4;
  reported[0].north = 0.3;
  reported[0].up = 0.9;
  reported[0].heading = 0.02;
  // rows[1] reports nothing: the session's model alone.
  Project p = Project::create(path("p.gpkg"));
  auto o = options();
  o.sensor_model = model;
  o.reported = reported;
  p.import(rows, references(), o);
  const auto expect_figures = [&](const tnav::Calibration* cal, const tnav::SensorModel& base) {
    const auto targets = p.targets(std::string("s1"));
    for (std::size_t i = 0; i < 2; ++i)
    {
      const tnav::Observation obs = cal ? tnav::apply(*cal, rows[i].observation) : rows[i].observation;
      const tnav::SensorModel m = tnav::sensor_model_for(reported[i], base);
      const auto f = tnav::target_figures(tnav::target_covariance(obs, m));
      EXPECT_NEAR(*targets[i].ce90, f.ce90, 1e-9) << i;
      EXPECT_NEAR(*targets[i].le90, f.le90, 1e-9) << i;
      EXPECT_NEAR(*targets[i].sep, f.sep50, 1e-9) << i;
    }
    // The first shot's own sigmas replaced the model's random parts: another figure than the
    // model alone gives.
    const auto plain = tnav::target_figures(
      tnav::target_covariance(cal ? tnav::apply(*cal, rows[0].observation) : rows[0].observation, base));
    EXPECT_GT(std::abs(*targets[0].le90 - plain.le90), 0.01);
  };
  expect_figures(nullptr, model);
  tnav::Calibration cal;
  cal.heading_bias = 0.1;
  tnav::SensorModel after = model;
  after.heading.bias = 0.01;
  p.store_calibration("s1", "exact", cal, 0.01, "{}", after);
  expect_figures(&cal, after);
  {
    RawDb db(path("p.gpkg"));
    EXPECT_EQ(db.real("SELECT reported_sigma_up_m FROM observations WHERE name = 'T1'"), 0.9);
    EXPECT_EQ(db.text("SELECT reported_sigma_east_m IS NULL FROM observations WHERE name = 'T2'"), "1");
  }
  // A negative sigma, or not one per sighting, is refused and nothing is written.
  std::vector<tnav::ShotSigma> bad(1);
  bad[0].up = -1;
  auto ob = options();
  ob.reported = bad;
  const std::vector<tnav::Sighting> one{sighting("T9", 10, 500, 9)};
  EXPECT_NE(error_of([&] { (void)p.import(one, {}, ob); }).find("reported 1-sigma"), std::string::npos);
  ob.reported = reported;
  EXPECT_THROW((void)p.import(one, {}, ob), std::invalid_argument);
  EXPECT_EQ(p.targets(std::string("s1")).size(), 2u);
}

TEST_F(ProjectTest, UnknownSessionNamesTheKnownOnes)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(survey(), {}, options("alpha"));
  const std::string message = error_of([&] { (void)p.targets(std::string("beta")); });
  EXPECT_NE(message.find("'beta'"), std::string::npos);
  EXPECT_NE(message.find("'alpha'"), std::string::npos);
}

// tnav's own R-tree indexes (the GeoPackage extension, with the triggers GDAL makes, which call
// ST_* functions plain SQLite does not have) follow every write: import, calibration, removal.
TEST_F(ProjectTest, WritesThroughGdalStyleRtreeTriggers)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(survey(), {}, options());
  std::vector<tnav::Sighting> more{sighting("T9", 10, 100, 8)};
  p.import(more, {}, options());
  tnav::Calibration cal;
  cal.heading_bias = 0.1;
  p.store_calibration("s1", "paper", cal, 0, "{}");
  RawDb db(path("p.gpkg"));
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_shots_geom"), 3);
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_targets_geom"), db.integer("SELECT count(*) FROM targets"));
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_observer_positions_geom"),
    db.integer("SELECT count(*) FROM observer_positions"));
  const auto t = p.targets(std::string("s1")).back();
  // R-tree bounds are 32-bit floats, rounded outwards; after the calibration moved the shot.
  EXPECT_NEAR(std::stod(db.text("SELECT minx FROM rtree_shots_geom WHERE id = " + std::to_string(t.fid))),
    t.position.lon, 1e-4);
  ASSERT_TRUE(p.remove_observation(t.observation_id));
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_shots_geom"), 2);
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_targets_geom"), db.integer("SELECT count(*) FROM targets"));
}

// A bulk import packs each R-tree whole (rtree_pack.cpp writes SQLite's node format itself), a
// small one goes through the triggers, and a mid-sized one into a large tree inserts: after each,
// SQLite's own rtreecheck() passes, every row has one entry whose box holds its point, and a query
// through the tree (the module walking the packed nodes) finds every shot at its point.
TEST_F(ProjectTest, BulkImportPacksTheRtreesSqliteChecks)
{
  Project p = Project::create(path("p.gpkg"));
  std::size_t line = 2;
  const auto batch = [&](std::size_t n, const std::string& prefix) {
    std::vector<tnav::Sighting> out;
    for (std::size_t i = 0; i < n; ++i, ++line)
    {
      const double heading = std::fmod(static_cast<double>(line) * 37.7, 360.0);
      const double range = 50.0 + std::fmod(static_cast<double>(line) * 911.3, 4000.0);
      out.push_back(sighting(prefix + std::to_string(i), heading, range, line));
    }
    return out;
  };
  const auto check = [&](const std::string& when) {
    RawDb db(path("p.gpkg"));
    for (const std::string table : {"shots", "targets", "observer_positions", "stations"})
    {
      const std::string rtree = "rtree_" + table + "_geom";
      EXPECT_EQ(db.text("SELECT rtreecheck('" + rtree + "')"), "ok") << table << " " << when;
      EXPECT_EQ(db.integer("SELECT count(*) FROM " + rtree), db.integer("SELECT count(*) FROM " + table))
        << table << " " << when;
    }
    EXPECT_EQ(db.integer("SELECT count(*) FROM shots s JOIN rtree_shots_geom r ON r.id = s.fid WHERE r.minx <= s.lon "
                         "AND s.lon <= r.maxx AND r.miny <= s.lat AND s.lat <= r.maxy"),
      db.integer("SELECT count(*) FROM shots"))
      << when;
    EXPECT_EQ(db.integer("SELECT count(*) FROM shots s WHERE s.fid % 7 = 0 AND s.fid IN (SELECT id FROM "
                         "rtree_shots_geom WHERE minx <= s.lon + 1e-6 AND maxx >= s.lon - 1e-6 AND miny <= s.lat + "
                         "1e-6 AND maxy >= s.lat - 1e-6)"),
      db.integer("SELECT count(*) FROM shots WHERE fid % 7 = 0"))
      << when;
  };
  p.import(batch(3000, "A"), {}, options("s1"));
  check("after the first bulk import (packed)");
  p.import(batch(5, "B"), {}, options("s1"));
  check("after a small import (the triggers)");
  p.import(batch(280, "C"), {}, options("s2"));
  check("after a bulk import of a few rows into a large tree (inserted)");
  p.import(batch(4000, "D"), {}, options("s3"));
  check("after a second bulk import (packed again over the old entries)");
  const auto t = p.targets(std::string("s1")).front();
  ASSERT_TRUE(p.remove_observation(t.observation_id));
  check("after a removal");
}

// A bulk import writes the target of a name shot once beside its shot and estimates the others
// (shot again in the input or already in the session): the layer is the one the whole session's
// rewrite gives (a calibration recomputes every target from the shots), the R-trees pass
// rtreecheck() and the foreign keys hold although the import did not check them.
TEST_F(ProjectTest, BulkImportWritesTheTargetsAWholeRewriteGives)
{
  Project p = Project::create(path("p.gpkg"));
  std::size_t line = 2;
  const auto batch = [&](std::size_t n, const std::string& prefix, std::size_t repeat_every) {
    std::vector<tnav::Sighting> out;
    for (std::size_t i = 0; i < n; ++i, ++line)
    {
      const double heading = std::fmod(static_cast<double>(line) * 37.7, 360.0);
      const std::string name = repeat_every > 0 && i % repeat_every == 0 ? "R" + std::to_string(i % 7) : prefix + std::to_string(i);
      out.push_back(sighting(name, heading, 300.0 + 0.01 * static_cast<double>(i), line));
    }
    return out;
  };
  p.import(batch(600, "A", 50), {}, options("s1"));
  p.import(batch(400, "A", 40), {}, options("s1")); // A0.. again (now in the session), R0..R6 again
  const auto rows = [&] {
    RawDb db(path("p.gpkg"));
    return db.text("SELECT group_concat(r, '|') FROM (SELECT name || ',' || motion || ',' || shots || ',' || used || "
                   "',' || first_time || ',' || last_time || ',' || printf('%.9f %.9f', lat, lon) AS r FROM targets "
                   "ORDER BY name)");
  };
  const std::string imported = rows();
  {
    RawDb db(path("p.gpkg"));
    EXPECT_EQ(db.integer("SELECT count(*) FROM targets"), db.integer("SELECT count(DISTINCT name) FROM shots"));
    EXPECT_EQ(db.integer("SELECT shots FROM targets WHERE name = 'A1'"), 2);
    EXPECT_EQ(db.integer("SELECT shots FROM targets WHERE name = 'A599'"), 1);
    for (const std::string table : {"shots", "targets", "observer_positions"})
    {
      EXPECT_EQ(db.text("SELECT rtreecheck('rtree_" + table + "_geom')"), "ok") << table;
    }
  }
  EXPECT_TRUE(p.check_integrity().ok);
  tnav::Calibration none;
  p.store_calibration("s1", "exact", none, 0.0, R"({"method":"exact"})");
  EXPECT_EQ(rows(), imported);
}

// The real client: GDAL adds its R-tree, then tnav imports and calibrates through GDAL's triggers,
// and GDAL's validator passes the file after each step.
TEST_F(ProjectTest, GdalEditedFileImportsAndCalibrates)
{
  if (std::system("command -v ogrinfo > /dev/null 2>&1") != 0 || !fs::exists("/usr/bin/python3"))
  {
    GTEST_SKIP() << "GDAL is not installed (scripts/install-deps.sh installs gdal-bin and python3-gdal)";
  }
  const std::string file = path("p.gpkg").string();
  const std::string validate = "/usr/bin/python3 -m osgeo_utils.samples.validate_gpkg '" + file + "'";
  {
    Project p = Project::create(file);
    p.import(survey(), references(), options());
  }
  // GDAL edits the shots through their R-tree triggers.
  ASSERT_EQ(std::system(("ogrinfo -q -update '" + file + "' -sql \"UPDATE shots SET geom = geom\" > /dev/null").c_str()), 0);
  ASSERT_EQ(std::system(validate.c_str()), 0);
  Project p = Project::open(file);
  std::vector<tnav::Sighting> more{sighting("T7", 77, 700, 7)};
  p.import(more, {}, options());
  tnav::Calibration cal;
  cal.heading_bias = -0.3;
  cal.range_scale = 0.999;
  p.store_calibration("s1", "exact", cal, 0.01, R"({"method":"exact"})");
  EXPECT_TRUE(p.check_integrity().ok);
  EXPECT_EQ(std::system(validate.c_str()), 0) << "after calibrating";
  RawDb db(file);
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_shots_geom"), 3);
  const auto t = p.targets(std::string("s1"));
  EXPECT_NEAR(db.real("SELECT maxy FROM rtree_shots_geom WHERE id = " + std::to_string(t[0].fid)), t[0].position.lat,
    1e-4);
}

TEST_F(ProjectTest, ReadOnlyOpenCannotWrite)
{
  (void)Project::create(path("p.gpkg"));
  Project p = Project::open(path("p.gpkg"), tnav::storage::OpenMode::read_only);
  EXPECT_NE(error_of([&] { p.import(survey(), {}, options()); }).find("read-only"), std::string::npos);
}

} // namespace

namespace
{

TEST_F(ProjectTest, ATrackedCalibrationIsReadBackFromItsReportAndHoldsAtEachShotsTime)
{
  Project p = Project::create(path("p.gpkg"));
  const auto rows = survey(); // T1 at t0 + 2 s, T2 at t0 + 3 s
  p.import(rows, references(), options());
  const double t0 = 1.8e9;
  tnav::Calibration cal;
  cal.heading_bias = 0.2;
  cal.track = {{t0 + 2, 0.1, 0.05, 0.01, 0.004}, {t0 + 4, 0.3, 0.05, 0.03, 0.004}};
  const auto epoch = [](double time, double heading, double sigma) {
    return R"({"time":)" + std::to_string(time) + R"(,"heading_bias_deg":)" + std::to_string(heading) +
           R"(,"pitch_bias_deg":0.05,"heading_sigma_deg":)" + std::to_string(sigma) + R"(,"pitch_sigma_deg":0.004})";
  };
  const std::string report =
    R"({"method":"track","track":[)" + epoch(t0 + 2, 0.1, 0.01) + "," + epoch(t0 + 4, 0.3, 0.03) + "]}";
  tnav::SensorModel after = tnav::SensorModel::paper();
  (void)p.store_calibration("s1", "track", cal, 0.0, report, after);
  const auto stored = p.active_calibration("s1");
  ASSERT_TRUE(stored);
  ASSERT_EQ(stored->calibration.track.size(), 2U);
  EXPECT_EQ(stored->calibration.track[1].time, t0 + 4);
  EXPECT_EQ(stored->calibration.track[1].heading_sigma_deg, 0.03);

  const auto targets = p.targets(std::string("s1"));
  ASSERT_EQ(targets.size(), 2U);
  for (std::size_t i = 0; i < 2; ++i)
  {
    // T1 at the first epoch (0.1 deg, 1-sigma 0.01), T2 halfway to the second (0.2, 0.02).
    const double bias = i == 0 ? 0.1 : 0.2;
    const double sigma = i == 0 ? 0.01 : 0.02;
    tnav::Observation corrected = rows[i].observation;
    corrected.attitude.heading -= bias;
    corrected.attitude.pitch -= 0.05;
    expect_same_position(targets[i].position, tnav::locate(corrected).geodetic);
    tnav::SensorModel m = after;
    m.heading.bias = sigma;
    m.pitch.bias = 0.004;
    EXPECT_NEAR(*targets[i].ce90, tnav::target_figures(tnav::target_covariance(corrected, m)).ce90, 1e-9);
  }

  // A track calibration whose report lost its epochs is refused, and nothing is stored.
  EXPECT_NE(error_of([&] { (void)p.store_calibration("s1", "track", cal, 0.0, "{}", after); }).find("no bias epochs"),
    std::string::npos);
  EXPECT_EQ(p.calibrations("s1").size(), 1U);
}

} // namespace
