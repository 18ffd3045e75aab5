// The project file: GeoPackage header and tables, import (atomic, duplicates, names), calibration
// storage and recomputation, migrations, refusals. Each test works in its own temporary directory.

#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>

namespace
{

namespace fs = std::filesystem;
using tnav::storage::Project;

class ProjectTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("tnav_storage_") + info->test_suite_name() + "_" + info->name() +
                                        "_" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  [[nodiscard]] fs::path path(const std::string& name) const { return dir_ / name; }

  fs::path dir_;
};

// Raw SQL access beside tnav, as another client would have.
class RawDb
{
public:
  explicit RawDb(const fs::path& file, bool write = false)
  {
    EXPECT_EQ(sqlite3_open_v2(file.string().c_str(), &db_, write ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY,
                nullptr),
      SQLITE_OK);
  }
  ~RawDb() { sqlite3_close(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  std::string text(const std::string& sql)
  {
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db_);
    std::string out;
    if (sqlite3_step(s) == SQLITE_ROW && sqlite3_column_type(s, 0) != SQLITE_NULL)
    {
      out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    }
    sqlite3_finalize(s);
    return out;
  }
  std::int64_t integer(const std::string& sql) { return std::stoll(text(sql)); }
  double real(const std::string& sql)
  {
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db_);
    const double v = sqlite3_step(s) == SQLITE_ROW ? sqlite3_column_double(s, 0) : std::nan("");
    sqlite3_finalize(s);
    return v;
  }
  int exec(const std::string& sql) { return sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr); }
  /// The details of `EXPLAIN QUERY PLAN sql`, one step a line.
  std::string plan(const std::string& sql)
  {
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, ("EXPLAIN QUERY PLAN " + sql).c_str(), -1, &s, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db_);
    std::string out;
    while (sqlite3_step(s) == SQLITE_ROW)
    {
      out += reinterpret_cast<const char*>(sqlite3_column_text(s, 3));
      out += '\n';
    }
    sqlite3_finalize(s);
    return out;
  }
  [[nodiscard]] std::string error() const { return sqlite3_errmsg(db_); }

private:
  sqlite3* db_ = nullptr;
};

tnav::Sighting sighting(std::string name, double heading, double range, std::size_t line,
  tnav::SightingKind kind = tnav::SightingKind::target)
{
  tnav::Sighting s;
  s.name = std::move(name);
  s.kind = kind;
  s.line = line;
  s.observation = {1.8e9 + static_cast<double>(line), {45, 126, 200}, {heading, 2, 0}, range};
  return s;
}

std::vector<tnav::Sighting> survey()
{
  return {sighting("T1", 30, 1000, 2), sighting("T2", 120, 850, 3),
    sighting("R1", 200, 400, 4, tnav::SightingKind::reference)};
}

std::vector<tnav::ReferencePoint> references()
{
  return {{"R1", {44.9966, 125.9984, 203.5}, 0.05}};
}

tnav::storage::ImportOptions options(const std::string& session = "s1")
{
  tnav::storage::ImportOptions o;
  o.session = session;
  o.source = "obs.csv";
  o.references_source = "ref.csv";
  return o;
}

// A project file of an older schema, made from its SQL (tests/storage/fixtures/schema-N.sql: the
// DDL of that version and a session 's1' with targets T1 and T2, reference point R1 and an active
// calibration, as tnav wrote them) with SQLite, as `sqlite3 FILE < schema-N.sql` does.
void load_fixture(int version, const fs::path& file)
{
  const fs::path sql = fs::path(TNAV_STORAGE_FIXTURES) / ("schema-" + std::to_string(version) + ".sql");
  std::ifstream in(sql);
  ASSERT_TRUE(in) << sql;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(file.string().c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, text.c_str(), nullptr, nullptr, &error);
  const std::string message = error != nullptr ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << message;
}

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

// Targets come from the batch kernel (batch.hpp), within 1e-8 m of the one-observation `locate`:
// 1e-12 deg is 0.1 um.
void expect_same_position(const tnav::Geodetic& a, const tnav::Geodetic& b)
{
  EXPECT_NEAR(a.lat, b.lat, 1e-12);
  EXPECT_NEAR(a.lon, b.lon, 1e-12);
  EXPECT_NEAR(a.h, b.h, 1e-8);
}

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
    3);
  EXPECT_EQ(db.integer("SELECT count(*) FROM gpkg_contents WHERE data_type = 'attributes' AND srs_id IS NULL"), 4);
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
      << "-- (the migration tests in tests/storage/project_test.cpp and tests/cli/test_project.py do).\n"
      << "PRAGMA application_id = 1196444487;\nPRAGMA user_version = 10300;\n";
  sql.close();
  ASSERT_EQ(std::system(("sqlite3 '" + file.string() + "' .dump >> '" + out.string() + "'").c_str()), 0);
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

TEST_F(ProjectTest, UnknownSessionNamesTheKnownOnes)
{
  Project p = Project::create(path("p.gpkg"));
  p.import(survey(), {}, options("alpha"));
  const std::string message = error_of([&] { (void)p.targets(std::string("beta")); });
  EXPECT_NE(message.find("'beta'"), std::string::npos);
  EXPECT_NE(message.find("'alpha'"), std::string::npos);
}

TEST_F(ProjectTest, WritesThroughGdalStyleRtreeTriggers)
{
  {
    Project p = Project::create(path("p.gpkg"));
    p.import(survey(), {}, options());
  }
  {
    // What GDAL adds when it opens the file for update: an R-tree whose triggers call ST_* functions
    // that plain SQLite does not have.
    RawDb db(path("p.gpkg"), true);
    ASSERT_EQ(db.exec("CREATE VIRTUAL TABLE rtree_targets_geom USING rtree(id, minx, maxx, miny, maxy);"
                      "CREATE TRIGGER rtree_targets_geom_update1 AFTER UPDATE OF geom ON targets "
                      "WHEN OLD.fid = NEW.fid AND (NEW.geom NOTNULL AND NOT ST_IsEmpty(NEW.geom)) BEGIN "
                      "INSERT OR REPLACE INTO rtree_targets_geom VALUES (NEW.fid, ST_MinX(NEW.geom), "
                      "ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom)); END;"
                      "CREATE TRIGGER rtree_targets_geom_insert AFTER INSERT ON targets "
                      "WHEN (NEW.geom NOT NULL AND NOT ST_IsEmpty(NEW.geom)) BEGIN "
                      "INSERT OR REPLACE INTO rtree_targets_geom VALUES (NEW.fid, ST_MinX(NEW.geom), "
                      "ST_MaxX(NEW.geom), ST_MinY(NEW.geom), ST_MaxY(NEW.geom)); END;"),
      SQLITE_OK)
      << db.error();
  }
  Project p = Project::open(path("p.gpkg"));
  std::vector<tnav::Sighting> more{sighting("T9", 10, 100, 8)};
  p.import(more, {}, options());
  tnav::Calibration cal;
  cal.heading_bias = 0.1;
  p.store_calibration("s1", "paper", cal, 0, "{}");
  RawDb db(path("p.gpkg"));
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_targets_geom"), 3);
  const auto t = p.targets(std::string("s1")).back();
  // R-tree bounds are 32-bit floats, rounded outwards.
  EXPECT_NEAR(std::stod(db.text("SELECT minx FROM rtree_targets_geom WHERE id = " + std::to_string(t.fid))),
    t.position.lon, 1e-4);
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
  ASSERT_EQ(std::system(("ogrinfo -q '" + file + "' -sql \"SELECT CreateSpatialIndex('targets', 'geom')\" > /dev/null").c_str()), 0);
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
  EXPECT_EQ(db.integer("SELECT count(*) FROM rtree_targets_geom"), 3);
  const auto t = p.targets(std::string("s1"));
  EXPECT_NEAR(db.real("SELECT maxy FROM rtree_targets_geom WHERE id = " + std::to_string(t[0].fid)), t[0].position.lat,
    1e-4);
}

TEST_F(ProjectTest, ReadOnlyOpenCannotWrite)
{
  (void)Project::create(path("p.gpkg"));
  Project p = Project::open(path("p.gpkg"), tnav::storage::OpenMode::read_only);
  EXPECT_NE(error_of([&] { p.import(survey(), {}, options()); }).find("read-only"), std::string::npos);
}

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
  expect_search("SELECT t.fid FROM targets t JOIN observations o ON o.id = t.observation_id "
                "WHERE t.observation_id = ? ORDER BY t.observation_id",
    "sqlite_autoindex_targets_1 (observation_id=?)");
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

} // namespace
