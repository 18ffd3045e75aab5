// The schema: files of every older schema (tests/storage/fixtures/schema-N.sql) read as they are and
// migrate on a read-write open, valid GeoPackages after it; newer and foreign files are refused.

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

TEST_F(ProjectTest, AFirstSchemaFileMigrates)
{
  load_fixture(1, path("old.gpkg"));
  {
    // Read-only: readable as it is, not migrated.
    const Project ro = Project::open(path("old.gpkg"), tnav::storage::OpenMode::read_only);
    EXPECT_EQ(ro.schema_version(), 1);
    EXPECT_EQ(ro.targets(std::nullopt).size(), 2U);
    EXPECT_FALSE(ro.targets(std::nullopt)[0].ce90);
    EXPECT_TRUE(ro.targets(std::nullopt)[0].calibrated);
    EXPECT_FALSE(ro.session("s1").calibrated_model);
  }
  {
    Project p = Project::open(path("old.gpkg"));
    EXPECT_EQ(p.schema_version(), tnav::storage::kSchemaVersion);
    EXPECT_EQ(p.targets(std::nullopt).size(), 2U);
    EXPECT_TRUE(p.targets(std::nullopt)[0].ce90) << "the migration recomputes the targets";
    EXPECT_TRUE(p.check_integrity().ok);
  }
  RawDb db(path("old.gpkg"));
  EXPECT_EQ(db.text("SELECT value FROM app_meta WHERE key = 'schema_version'"),
    std::to_string(tnav::storage::kSchemaVersion));
  EXPECT_EQ(db.integer("SELECT count(*) FROM pragma_table_info('targets') WHERE name IN ('ce90', 'le90', 'sep')"), 3);
  EXPECT_EQ(db.integer("SELECT count(*) FROM pragma_table_info('sessions') WHERE name LIKE 'sensor_%'"), 14);
  EXPECT_FALSE(fs::exists(path("old.gpkg.schema1.bak")));
}

TEST_F(ProjectTest, ASecondSchemaFileMigratesWithThePapersModel)
{
  // A file made by schema 2 (the DDL tnav wrote before the sensor model was kept), with a
  // calibration, as tnav 2 left it: figures under the paper's model.
  load_fixture(2, path("v2.gpkg"));
  {
    RawDb db(path("v2.gpkg"));
    EXPECT_EQ(db.text("SELECT value FROM app_meta WHERE key = 'schema_version'"), "2");
    EXPECT_EQ(db.integer("SELECT count(*) FROM pragma_table_info('sessions') WHERE name LIKE 'sensor_%'"), 0);
  }
  std::vector<double> ce90_before;
  {
    const Project ro = Project::open(path("v2.gpkg"), tnav::storage::OpenMode::read_only);
    EXPECT_EQ(ro.schema_version(), 2);
    EXPECT_EQ(ro.sessions().at(0).sensor_model.heading.bias, 0.2) << "schema 2 reads as the paper's model";
    for (const auto& t : ro.targets(std::nullopt))
    {
      ce90_before.push_back(t.ce90.value_or(-1));
    }
    ASSERT_EQ(ce90_before.size(), 2U);
    // As stored: the calibrated targets' figures under the paper's model.
    const auto rows = survey();
    const tnav::Calibration cal = ro.active_calibration("s1")->calibration;
    EXPECT_EQ(cal.heading_bias, 0.1);
    for (std::size_t i = 0; i < 2; ++i)
    {
      const auto f = tnav::target_figures(
        tnav::target_covariance(tnav::apply(cal, rows[i].observation), tnav::SensorModel::paper()));
      EXPECT_NEAR(ce90_before[i], f.ce90, 1e-9) << i;
    }
  }
  {
    Project p = Project::open(path("v2.gpkg"));
    EXPECT_EQ(p.schema_version(), tnav::storage::kSchemaVersion);
    const auto s = p.session("s1");
    EXPECT_EQ(tnav::systematic_variances(s.sensor_model), tnav::systematic_variances(tnav::SensorModel::paper()));
    EXPECT_EQ(tnav::random_variances(s.sensor_model), tnav::random_variances(tnav::SensorModel::paper()));
    EXPECT_FALSE(s.calibrated_model) << "a calibration stored before schema 3 has no model of its own";
    const auto targets = p.targets(std::nullopt);
    ASSERT_EQ(targets.size(), ce90_before.size());
    for (std::size_t i = 0; i < targets.size(); ++i)
    {
      EXPECT_NEAR(*targets[i].ce90, ce90_before[i], 1e-12) << "recomputed under the same (paper's) model";
    }
    EXPECT_TRUE(p.check_integrity().ok);
  }
  RawDb db(path("v2.gpkg"));
  EXPECT_EQ(db.text("SELECT value FROM app_meta WHERE key = 'schema_version'"), std::to_string(tnav::storage::kSchemaVersion));
  EXPECT_EQ(db.real("SELECT sensor_heading_bias_deg FROM sessions"), 0.2);
  EXPECT_EQ(db.real("SELECT sensor_range_bias_fraction FROM sessions"), 0.0015);
  EXPECT_EQ(db.text("SELECT sensor_heading_bias_deg IS NULL FROM calibrations"), "1");
  EXPECT_FALSE(fs::exists(path("v2.gpkg.schema2.bak")));
}

// A schema 3 file (the sensor model kept, no reported sigmas) reads as it is, and migrates with its
// figures unchanged and no reported sigma for its observations.
TEST_F(ProjectTest, AThirdSchemaFileMigratesWithItsModels)
{
  load_fixture(3, path("v3.gpkg"));
  std::vector<tnav::storage::TargetRow> before;
  {
    const Project ro = Project::open(path("v3.gpkg"), tnav::storage::OpenMode::read_only);
    EXPECT_EQ(ro.schema_version(), 3);
    const auto s = ro.session("s1");
    ASSERT_TRUE(s.calibrated_model);
    EXPECT_EQ(s.calibrated_model->heading.bias, 0.01);
    before = ro.targets(std::nullopt);
    ASSERT_EQ(before.size(), 2U);
    EXPECT_TRUE(std::isnan(before[0].reported.east));
  }
  Project p = Project::open(path("v3.gpkg"));
  EXPECT_EQ(p.schema_version(), tnav::storage::kSchemaVersion);
  const auto after = p.targets(std::nullopt);
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i)
  {
    EXPECT_EQ(after[i].name, before[i].name);
    expect_same_position(after[i].position, before[i].position);
    EXPECT_NEAR(*after[i].ce90, *before[i].ce90, 1e-12);
    EXPECT_NEAR(*after[i].sep, *before[i].sep, 1e-12);
  }
  EXPECT_TRUE(p.check_integrity().ok);
  RawDb db(path("v3.gpkg"));
  EXPECT_EQ(db.integer("SELECT count(*) FROM observations WHERE reported_sigma_east_m IS NOT NULL"), 0);
  EXPECT_FALSE(fs::exists(path("v3.gpkg.schema3.bak")));
}

// A schema 4 file migrates by adding schema 5's indexes: its rows, reported sigmas and figures stay
// as they are (no recompute).
TEST_F(ProjectTest, AFourthSchemaFileGetsTheIndexes)
{
  load_fixture(4, path("v4.gpkg"));
  std::vector<tnav::storage::TargetRow> before;
  {
    const Project ro = Project::open(path("v4.gpkg"), tnav::storage::OpenMode::read_only);
    EXPECT_EQ(ro.schema_version(), 4);
    before = ro.targets(std::nullopt);
    ASSERT_EQ(before.size(), 2U);
    EXPECT_EQ(before[0].reported.up, 0.9);
    EXPECT_EQ(ro.target(before[1].observation_id)->name, "T2");
  }
  {
    RawDb db(path("v4.gpkg"));
    EXPECT_EQ(db.integer("SELECT count(*) FROM sqlite_master WHERE name LIKE 'observations_%_name'"), 0);
  }
  Project p = Project::open(path("v4.gpkg"));
  EXPECT_EQ(p.schema_version(), tnav::storage::kSchemaVersion);
  const auto after = p.targets(std::nullopt);
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i)
  {
    EXPECT_EQ(after[i].position, before[i].position);
    EXPECT_EQ(after[i].ce90, before[i].ce90);
    EXPECT_EQ(std::isnan(after[i].reported.up), std::isnan(before[i].reported.up));
    if (!std::isnan(before[i].reported.up))
    {
      EXPECT_EQ(after[i].reported.up, before[i].reported.up);
    }
  }
  RawDb db(path("v4.gpkg"));
  EXPECT_EQ(db.integer("SELECT count(*) FROM sqlite_master WHERE type = 'index' AND name IN "
                       "('observations_target_name', 'observations_reference_name')"),
    2);
}

// Every older schema's file, migrated by a read-write open, is a GeoPackage GDAL's validator and
// ogrinfo accept, and tnav can write to it.
TEST_F(ProjectTest, MigratedFilesAreValidGeoPackages)
{
  if (std::system("command -v ogrinfo > /dev/null 2>&1") != 0 || !fs::exists("/usr/bin/python3"))
  {
    GTEST_SKIP() << "GDAL is not installed (scripts/install-deps.sh installs gdal-bin and python3-gdal)";
  }
  for (int version = 1; version < tnav::storage::kSchemaVersion; ++version)
  {
    const std::string file = path("v" + std::to_string(version) + ".gpkg").string();
    load_fixture(version, file);
    {
      Project p = Project::open(file);
      EXPECT_EQ(p.schema_version(), tnav::storage::kSchemaVersion);
      const std::vector<tnav::Sighting> more{sighting("T7", 77, 700, 7)};
      EXPECT_EQ(p.import(more, {}, options()).targets, 1);
      EXPECT_TRUE(p.check_integrity().ok);
    }
    EXPECT_EQ(std::system(("/usr/bin/python3 -m osgeo_utils.samples.validate_gpkg '" + file + "'").c_str()), 0)
      << "schema " << version;
    EXPECT_EQ(std::system(("ogrinfo -ro -q -al -so '" + file + "' > /dev/null").c_str()), 0) << "schema " << version;
  }
}

// Not run by the suite: writes tests/storage/fixtures/schema-<kSchemaVersion>.sql, the fixture of
// the current schema, with the rows the other fixtures hold; run it before adding a version
// (docs/developer-guide.md, "Add a schema version"), then say in its first line what the version has:
//   build/release/tests/tnav_storage_tests --gtest_also_run_disabled_tests --gtest_filter='*DumpsTheFixture*'
TEST_F(ProjectTest, DISABLED_DumpsTheFixtureOfTheCurrentSchema)
{
  const int version = tnav::storage::kSchemaVersion;
  const fs::path file = path("current.gpkg");
  {
    Project p = Project::create(file, {.name = "schema " + std::to_string(version)});
    const auto rows = survey();
    std::vector<tnav::ShotSigma> reported(rows.size());
    reported[0].east = 0.4;
    reported[0].north = 0.3;
    reported[0].up = 0.9;
    reported[0].heading = 0.02;
    auto o = options();
    o.reported = reported;
    p.import(rows, references(), o);
    tnav::Calibration cal;
    cal.heading_bias = 0.1;
    tnav::SensorModel after = tnav::SensorModel::paper();
    after.heading.bias = 0.01;
    after.pitch.bias = 0.01;
    p.store_calibration("s1", "exact", cal, 0.01, R"({"method":"exact","residual_rms_m":0.01})", after);
  }
  const fs::path out = fs::path(TNAV_STORAGE_FIXTURES) / ("schema-" + std::to_string(version) + ".sql");
  std::ofstream sql(out);
  sql << "-- A tnav project file of schema " << version << ": (say what this version adds).\n"
      << "-- The DDL is what storage/src/schema.cpp wrote for this version (git log -p storage/src/schema.cpp);\n"
      << "-- the rows are one session 's1' (targets T1 and T2, a reference sighting and reference point R1,\n"
      << "-- an active 'exact' calibration with its model, sigmas reported for T1), written by tnav at that\n"
      << "-- schema and dumped with sqlite3's .dump, which leaves out the GeoPackage header: it is set first.\n"
      << "-- Load it with\n"
      << "--   sqlite3 FILE.gpkg < schema-" << version << ".sql\n"
      << "-- (the migration tests in tests/storage/migration_test.cpp and tests/cli/test_project.py do).\n"
      << "PRAGMA application_id = 1196444487;\nPRAGMA user_version = 10300;\n";
  sql.close();
  ASSERT_EQ(std::system(("sqlite3 '" + file.string() + "' .dump >> '" + out.string() + "'").c_str()), 0);
}

TEST_F(ProjectTest, RefusesNewerAndForeignFiles)
{
  (void)Project::create(path("new.gpkg"));
  {
    RawDb db(path("new.gpkg"), true);
    ASSERT_EQ(db.exec("UPDATE app_meta SET value = '99' WHERE key = 'schema_version'"), SQLITE_OK);
  }
  EXPECT_NE(error_of([&] { (void)Project::open(path("new.gpkg")); }).find("newer tnav"), std::string::npos);

  std::ofstream(path("text.gpkg")) << "name,lat,lon,h\nthis is not a database, but long enough to look like one\n";
  EXPECT_NE(error_of([&] { (void)Project::open(path("text.gpkg")); }).find("not an SQLite database"),
    std::string::npos);

  {
    sqlite3* db = nullptr;
    sqlite3_open(path("plain.sqlite").string().c_str(), &db);
    sqlite3_exec(db, "CREATE TABLE t (x)", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  EXPECT_NE(error_of([&] { (void)Project::open(path("plain.sqlite")); }).find("not a tnav project"),
    std::string::npos);

  {
    sqlite3* db = nullptr;
    sqlite3_open(path("other.gpkg").string().c_str(), &db);
    sqlite3_exec(db, "PRAGMA application_id = 1196444487; PRAGMA user_version = 10300; CREATE TABLE t (x)", nullptr,
      nullptr, nullptr);
    sqlite3_close(db);
  }
  EXPECT_NE(error_of([&] { (void)Project::open(path("other.gpkg")); }).find("not a tnav project"),
    std::string::npos);
  EXPECT_NE(error_of([&] { (void)Project::open(path("missing.gpkg")); }).find("no such project file"),
    std::string::npos);
}

} // namespace
