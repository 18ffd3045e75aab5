// Import throughput: observations per second into a tnav project file (positioning and the
// targets' uncertainty included, and without the uncertainty), beside bare SQLite inserts in one
// transaction with one prepared statement a table, under the same journal and sync settings
// (DELETE, FULL): of the rows an import writes (into the project's own tables and indexes, with
// and without the R-trees), and of the observation rows alone. The import's sightings are each its
// own target from its own place (five rows an observation: the worst case); BM_TnavImportSurvey
// imports as many in a survey's shape (200 shots a target, 10000 a set-up, static targets: the
// static adjustment of each from its shots), beside the bare insert of the rows that shape writes
// (BM_BareSqliteInsertSurveyRows, with and without the R-trees). Also `measure --all` (every
// pair's inverse and its uncertainty) for 1e3 targets. Prints the ratios, from one run: on a
// shared machine, with repetitions interleaved at random and their medians (the bare inserts with
// the R-trees kept by their triggers take a minute each and are left out here),
//
//   build/release/tests/bench/tnav_bench_import --n=200000
//     --benchmark_filter='TnavImport|BareSqliteInsert/|WithoutRtree|SurveyRows/'
//     --benchmark_repetitions=3 --benchmark_enable_random_interleaving=true   (one line)

#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/pairs.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/geometry.hpp>
#include <tnav/storage/project.hpp>

#include "bench_support.hpp"

#include <benchmark/benchmark.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <unistd.h>
#include <filesystem>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace
{

namespace fs = std::filesystem;

std::size_t g_n = 20'000;

const std::vector<tnav::Sighting>& sightings(std::size_t n)
{
  static std::map<std::size_t, std::vector<tnav::Sighting>> cache;
  auto it = cache.find(n);
  if (it == cache.end())
  {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<tnav::Sighting> v(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      tnav::Sighting& s = v[i];
      s.name = std::to_string(i);
      s.name.insert(0, 1, 'T');
      s.line = i + 2;
      s.observation = {1.8e9 + 0.5 * static_cast<double>(i), {45 + 0.01 * u(rng), 126 + 0.01 * u(rng), 200},
        {360 * u(rng), 10 * u(rng) - 5, 0}, 50 + 1950 * u(rng)};
    }
    it = cache.emplace(n, std::move(v)).first;
  }
  return it->second;
}

// A survey's shape: the same number of observations of static targets, each shot 200 times,
// from set-ups of 10000 shots each (a tripod for 5000 s, its GNSS within 2 cm), the targets 100 m
// to 1 km away: an import writes an observation, an observer position and a shot a row, and one
// target and one station a name and a set-up.
const std::vector<tnav::Sighting>& survey_sightings(std::size_t n)
{
  static std::map<std::size_t, std::vector<tnav::Sighting>> cache;
  auto it = cache.find(n);
  if (it == cache.end())
  {
    std::mt19937_64 rng(2027);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> z;
    const tnav::LocalFrame frame({45, 126, 200});
    const std::size_t n_targets = std::max<std::size_t>(1, n / 200);
    std::vector<tnav::Geodetic> targets;
    for (std::size_t k = 0; k < n_targets; ++k)
    {
      const double a = 2 * 3.141592653589793 * u(rng);
      const double d = 100 + 900 * u(rng);
      targets.push_back(frame.geodetic({d * std::sin(a), d * std::cos(a), 40 * u(rng) - 20}));
    }
    std::vector<tnav::Sighting> v(n);
    tnav::Geodetic station;
    for (std::size_t i = 0; i < n; ++i)
    {
      if (i % 10'000 == 0)
      {
        station = frame.geodetic({200 * u(rng) - 100, 200 * u(rng) - 100, 0});
      }
      const tnav::Geodetic& target = targets[i % n_targets];
      const tnav::Inverse truth = tnav::inverse(station, target);
      tnav::Sighting& s = v[i];
      s.name = "T" + std::to_string(i % n_targets);
      s.line = i + 2;
      s.observation.time = 1.8e9 + 0.5 * static_cast<double>(i) + (i / 10'000) * 600.0;
      s.observation.observer = tnav::LocalFrame(station).geodetic({0.02 * z(rng), 0.02 * z(rng), 0.02 * z(rng)});
      s.observation.attitude = {std::fmod(truth.azimuth + 0.01 * z(rng) + 360, 360), truth.elevation + 0.01 * z(rng), 0};
      s.observation.range = truth.slant_range + 0.02 * z(rng);
    }
    it = cache.emplace(n, std::move(v)).first;
  }
  return it->second;
}

fs::path fresh_file(const char* name)
{
  const fs::path dir = fs::temp_directory_path() / ("tnav_bench_import_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / name;
  fs::remove(file);
  fs::remove(file.string() + "-journal");
  // The file system's work for the last run's file (its blocks' discard) done before the clock
  // starts, not charged to the next run.
  ::sync();
  return file;
}

void check(int rc, sqlite3* db)
{
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW)
  {
    throw std::runtime_error(sqlite3_errmsg(db));
  }
}

void BM_BareSqliteInsert(benchmark::State& state)
{
  const auto& rows = sightings(g_n);
  for (auto _ : state)
  {
    state.PauseTiming();
    const fs::path file = fresh_file("bare.sqlite");
    state.ResumeTiming();
    sqlite3* db = nullptr;
    check(sqlite3_open(file.string().c_str(), &db), db);
    check(sqlite3_exec(db,
            "PRAGMA journal_mode = DELETE; PRAGMA synchronous = FULL; "
            "CREATE TABLE observations (id INTEGER PRIMARY KEY, session_id INTEGER NOT NULL, kind TEXT NOT NULL, "
            "name TEXT NOT NULL, time DOUBLE NOT NULL, lat DOUBLE NOT NULL, lon DOUBLE NOT NULL, h DOUBLE NOT NULL, "
            "heading DOUBLE NOT NULL, pitch DOUBLE NOT NULL, roll DOUBLE NOT NULL, range DOUBLE NOT NULL, "
            "source TEXT, line INTEGER); BEGIN IMMEDIATE",
            nullptr, nullptr, nullptr),
      db);
    sqlite3_stmt* s = nullptr;
    check(sqlite3_prepare_v2(db,
            "INSERT INTO observations (session_id, kind, name, time, lat, lon, h, heading, pitch, roll, range, "
            "source, line) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            -1, &s, nullptr),
      db);
    for (const tnav::Sighting& r : rows)
    {
      const tnav::Observation& o = r.observation;
      sqlite3_bind_int64(s, 1, 1);
      sqlite3_bind_text(s, 2, "target", -1, SQLITE_STATIC);
      sqlite3_bind_text(s, 3, r.name.c_str(), static_cast<int>(r.name.size()), SQLITE_TRANSIENT);
      sqlite3_bind_double(s, 4, o.time);
      sqlite3_bind_double(s, 5, o.observer.lat);
      sqlite3_bind_double(s, 6, o.observer.lon);
      sqlite3_bind_double(s, 7, o.observer.h);
      sqlite3_bind_double(s, 8, o.attitude.heading);
      sqlite3_bind_double(s, 9, o.attitude.pitch);
      sqlite3_bind_double(s, 10, o.attitude.roll);
      sqlite3_bind_double(s, 11, o.range);
      sqlite3_bind_text(s, 12, "bench.csv", -1, SQLITE_STATIC);
      sqlite3_bind_int64(s, 13, static_cast<sqlite3_int64>(r.line));
      check(sqlite3_step(s), db);
      sqlite3_reset(s);
    }
    sqlite3_finalize(s);
    check(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), db);
    sqlite3_close(db);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * rows.size()));
}

// The GeoPackage functions the R-tree triggers call (tnav registers its own on each connection;
// a bare connection needs these), through the storage library's envelope reader.
template <int K>
void st_bound(sqlite3_context* ctx, int, sqlite3_value** argv)
{
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_value_blob(argv[0]));
  const auto e = tnav::storage::read_envelope({data, static_cast<std::size_t>(sqlite3_value_bytes(argv[0]))});
  if (!e || e->empty)
  {
    sqlite3_result_null(ctx);
    return;
  }
  const double v[] = {e->min_x, e->max_x, e->min_y, e->max_y};
  sqlite3_result_double(ctx, v[K]);
}

void st_is_empty(sqlite3_context* ctx, int, sqlite3_value** argv)
{
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_value_blob(argv[0]));
  const auto e = tnav::storage::read_envelope({data, static_cast<std::size_t>(sqlite3_value_bytes(argv[0]))});
  sqlite3_result_int(ctx, e && e->empty ? 1 : 0);
}

void register_st_functions(sqlite3* db)
{
  const int flags = SQLITE_UTF8 | SQLITE_DETERMINISTIC;
  check(sqlite3_create_function_v2(db, "ST_MinX", 1, flags, nullptr, st_bound<0>, nullptr, nullptr, nullptr), db);
  check(sqlite3_create_function_v2(db, "ST_MaxX", 1, flags, nullptr, st_bound<1>, nullptr, nullptr, nullptr), db);
  check(sqlite3_create_function_v2(db, "ST_MinY", 1, flags, nullptr, st_bound<2>, nullptr, nullptr, nullptr), db);
  check(sqlite3_create_function_v2(db, "ST_MaxY", 1, flags, nullptr, st_bound<3>, nullptr, nullptr, nullptr), db);
  check(sqlite3_create_function_v2(db, "ST_IsEmpty", 1, flags, nullptr, st_is_empty, nullptr, nullptr, nullptr), db);
}

// The rows a tnav import writes (an observation, its observer position, its shot, its named target
// and, the observer having moved, its station, with the geometry blobs, into the project's own
// tables, indexes, R-trees and foreign keys), written by hand row by row with positions computed
// before the clock starts.
//
// `survey`: the rows an import of survey_sightings writes, an observation, its observer position
// and its shot (with its residual, test and flag) a sighting, a named target a name (at its first
// shot) and a station a set-up.
void bare_project_rows(benchmark::State& state, bool foreign_keys, bool rtree = true, bool survey = false)
{
  const auto& rows = survey ? survey_sightings(g_n) : sightings(g_n);
  const std::size_t names = survey ? std::max<std::size_t>(1, g_n / 200) : rows.size();
  const std::size_t setup = survey ? 10'000 : 1;
  std::vector<tnav::TargetFix> fixes(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    fixes[i] = tnav::locate(rows[i].observation);
  }
  for (auto _ : state)
  {
    state.PauseTiming();
    const fs::path file = fresh_file("rows.gpkg");
    (void)tnav::storage::Project::create(file);
    state.ResumeTiming();
    sqlite3* db = nullptr;
    check(sqlite3_open(file.string().c_str(), &db), db);
    register_st_functions(db);
    const std::string begin =
      std::string("PRAGMA journal_mode = DELETE; PRAGMA synchronous = FULL; PRAGMA foreign_keys = ") +
      (foreign_keys ? "ON" : "OFF") +
      "; BEGIN IMMEDIATE; INSERT INTO sessions (name, origin_lat, origin_lon, origin_h) VALUES ('bench', 45, 126, 200)";
    check(sqlite3_exec(db, begin.c_str(), nullptr, nullptr, nullptr), db);
    if (!rtree)
    {
      for (const char* layer : {"shots", "observer_positions", "targets", "stations"})
      {
        const std::string drop = std::string("DROP TRIGGER rtree_") + layer + "_geom_insert";
        check(sqlite3_exec(db, drop.c_str(), nullptr, nullptr, nullptr), db);
      }
    }
    sqlite3_stmt* obs = nullptr;
    sqlite3_stmt* pos = nullptr;
    sqlite3_stmt* tgt = nullptr;
    check(sqlite3_prepare_v2(db,
            "INSERT INTO observations (session_id, kind, name, time, lat, lon, h, heading, pitch, roll, range, "
            "source, line) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            -1, &obs, nullptr),
      db);
    check(sqlite3_prepare_v2(db,
            "INSERT INTO observer_positions (geom, session_id, observation_id, session, sighted, time, lat, lon, h, "
            "heading, pitch) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            -1, &pos, nullptr),
      db);
    check(sqlite3_prepare_v2(db,
            survey ? "INSERT INTO shots (geom, session_id, observation_id, name, session, time, lat, lon, h, e, n, u, "
                     "calibrated, calibration_id, ce90, le90, sep, station, residual_m, test, flag) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 0.01, 0.5, 'used')"
                   : "INSERT INTO shots (geom, session_id, observation_id, name, session, time, lat, lon, h, e, n, u, "
                     "calibrated, calibration_id, ce90, le90, sep, station) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            -1, &tgt, nullptr),
      db);
    sqlite3_stmt* named = nullptr;
    check(sqlite3_prepare_v2(db,
            "INSERT INTO targets (geom, session_id, session, name, motion, motion_given, shots, used, first_time, "
            "last_time, lat, lon, h, e, n, u, calibrated) "
            "VALUES (?, 1, 'bench', ?, 'static', 0, 1, 1, ?, ?, ?, ?, ?, ?, ?, ?, 0)",
            -1, &named, nullptr),
      db);
    sqlite3_stmt* station = nullptr;
    check(sqlite3_prepare_v2(db,
            "INSERT INTO stations (geom, session_id, session, station, first_time, last_time, first_seconds, "
            "last_seconds, seconds, observations, lat, lon, h) VALUES (?, 1, 'bench', ?, ?, ?, ?, ?, 0, 1, ?, ?, ?)",
            -1, &station, nullptr),
      db);
    for (std::size_t i = 0; i < rows.size(); ++i)
    {
      const tnav::Sighting& r = rows[i];
      const tnav::Observation& o = r.observation;
      sqlite3_bind_int64(obs, 1, 1);
      sqlite3_bind_text(obs, 2, "target", -1, SQLITE_STATIC);
      sqlite3_bind_text(obs, 3, r.name.c_str(), static_cast<int>(r.name.size()), SQLITE_TRANSIENT);
      sqlite3_bind_double(obs, 4, o.time);
      sqlite3_bind_double(obs, 5, o.observer.lat);
      sqlite3_bind_double(obs, 6, o.observer.lon);
      sqlite3_bind_double(obs, 7, o.observer.h);
      sqlite3_bind_double(obs, 8, o.attitude.heading);
      sqlite3_bind_double(obs, 9, o.attitude.pitch);
      sqlite3_bind_double(obs, 10, o.attitude.roll);
      sqlite3_bind_double(obs, 11, o.range);
      sqlite3_bind_text(obs, 12, "bench.csv", -1, SQLITE_STATIC);
      sqlite3_bind_int64(obs, 13, static_cast<sqlite3_int64>(r.line));
      check(sqlite3_step(obs), db);
      sqlite3_reset(obs);
      const sqlite3_int64 id = sqlite3_last_insert_rowid(db);
      const auto observer_blob = tnav::storage::point_z_blob(o.observer);
      sqlite3_bind_blob(pos, 1, observer_blob.data(), 37, SQLITE_TRANSIENT);
      sqlite3_bind_int64(pos, 2, 1);
      sqlite3_bind_int64(pos, 3, id);
      sqlite3_bind_text(pos, 4, "bench", -1, SQLITE_STATIC);
      sqlite3_bind_text(pos, 5, r.name.c_str(), static_cast<int>(r.name.size()), SQLITE_TRANSIENT);
      sqlite3_bind_text(pos, 6, "2026-12-14T10:00:00.000Z", -1, SQLITE_STATIC);
      sqlite3_bind_double(pos, 7, o.observer.lat);
      sqlite3_bind_double(pos, 8, o.observer.lon);
      sqlite3_bind_double(pos, 9, o.observer.h);
      sqlite3_bind_double(pos, 10, o.attitude.heading);
      sqlite3_bind_double(pos, 11, o.attitude.pitch);
      check(sqlite3_step(pos), db);
      sqlite3_reset(pos);
      const tnav::TargetFix& f = fixes[i];
      const auto target_blob = tnav::storage::point_z_blob(f.geodetic);
      sqlite3_bind_blob(tgt, 1, target_blob.data(), 37, SQLITE_TRANSIENT);
      sqlite3_bind_int64(tgt, 2, 1);
      sqlite3_bind_int64(tgt, 3, id);
      sqlite3_bind_text(tgt, 4, r.name.c_str(), static_cast<int>(r.name.size()), SQLITE_TRANSIENT);
      sqlite3_bind_text(tgt, 5, "bench", -1, SQLITE_STATIC);
      sqlite3_bind_text(tgt, 6, "2026-12-14T10:00:00.000Z", -1, SQLITE_STATIC);
      sqlite3_bind_double(tgt, 7, f.geodetic.lat);
      sqlite3_bind_double(tgt, 8, f.geodetic.lon);
      sqlite3_bind_double(tgt, 9, f.geodetic.h);
      sqlite3_bind_double(tgt, 10, f.enu.x());
      sqlite3_bind_double(tgt, 11, f.enu.y());
      sqlite3_bind_double(tgt, 12, f.enu.z());
      sqlite3_bind_int(tgt, 13, 0);
      sqlite3_bind_null(tgt, 14);
      sqlite3_bind_null(tgt, 15);
      sqlite3_bind_null(tgt, 16);
      sqlite3_bind_null(tgt, 17);
      sqlite3_bind_int64(tgt, 18, static_cast<sqlite3_int64>(i / setup + 1));
      check(sqlite3_step(tgt), db);
      sqlite3_reset(tgt);
      if (i < names)
      {
        sqlite3_bind_blob(named, 1, target_blob.data(), 37, SQLITE_TRANSIENT);
        sqlite3_bind_text(named, 2, r.name.c_str(), static_cast<int>(r.name.size()), SQLITE_TRANSIENT);
        sqlite3_bind_text(named, 3, "2026-12-14T10:00:00.000Z", -1, SQLITE_STATIC);
        sqlite3_bind_text(named, 4, "2026-12-14T10:00:00.000Z", -1, SQLITE_STATIC);
        sqlite3_bind_double(named, 5, f.geodetic.lat);
        sqlite3_bind_double(named, 6, f.geodetic.lon);
        sqlite3_bind_double(named, 7, f.geodetic.h);
        sqlite3_bind_double(named, 8, f.enu.x());
        sqlite3_bind_double(named, 9, f.enu.y());
        sqlite3_bind_double(named, 10, f.enu.z());
        check(sqlite3_step(named), db);
        sqlite3_reset(named);
      }
      if (i % setup != 0)
      {
        continue;
      }
      sqlite3_bind_blob(station, 1, observer_blob.data(), 37, SQLITE_TRANSIENT);
      sqlite3_bind_int64(station, 2, static_cast<sqlite3_int64>(i / setup + 1));
      sqlite3_bind_text(station, 3, "2026-12-14T10:00:00.000Z", -1, SQLITE_STATIC);
      sqlite3_bind_text(station, 4, "2026-12-14T10:00:00.000Z", -1, SQLITE_STATIC);
      sqlite3_bind_double(station, 5, o.time);
      sqlite3_bind_double(station, 6, o.time);
      sqlite3_bind_double(station, 7, o.observer.lat);
      sqlite3_bind_double(station, 8, o.observer.lon);
      sqlite3_bind_double(station, 9, o.observer.h);
      check(sqlite3_step(station), db);
      sqlite3_reset(station);
    }
    sqlite3_finalize(obs);
    sqlite3_finalize(pos);
    sqlite3_finalize(tgt);
    sqlite3_finalize(named);
    sqlite3_finalize(station);
    check(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), db);
    sqlite3_close(db);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * rows.size()));
}

void BM_BareSqliteInsertProjectRows(benchmark::State& state)
{
  bare_project_rows(state, true);
}

// The same without the foreign keys' checks: what they cost.
void BM_BareSqliteInsertProjectRowsWithoutForeignKeys(benchmark::State& state)
{
  bare_project_rows(state, false);
}

// The same without the R-tree indexes (their insert triggers dropped in the transaction, and the
// trees left empty, which an import does not do): what writing the rows alone costs, the floor
// of an import's SQLite work.
void BM_BareSqliteInsertProjectRowsWithoutRtree(benchmark::State& state)
{
  bare_project_rows(state, true, false);
}

// The rows an import in the survey's shape writes (BM_TnavImportSurvey's), as above, and without
// the R-trees: the floor of its SQLite work.
void BM_BareSqliteInsertSurveyRows(benchmark::State& state)
{
  bare_project_rows(state, true, true, true);
}

void BM_BareSqliteInsertSurveyRowsWithoutRtree(benchmark::State& state)
{
  bare_project_rows(state, true, false, true);
}

void tnav_import(benchmark::State& state, bool uncertainty, bool survey = false)
{
  const auto& rows = survey ? survey_sightings(g_n) : sightings(g_n);
  for (auto _ : state)
  {
    state.PauseTiming();
    const fs::path file = fresh_file("project.gpkg");
    tnav::storage::Project project = tnav::storage::Project::create(file);
    tnav::storage::ImportOptions options;
    options.session = "bench";
    options.source = "bench.csv";
    options.uncertainty = uncertainty;
    if (survey)
    {
      // The unit's random parts, as the survey was shot: its targets are found static.
      tnav::SensorModel m = tnav::SensorModel::paper();
      m.heading.sigma = m.pitch.sigma = 0.01;
      m.range.constant.sigma = 0.02;
      m.east.sigma = m.north.sigma = m.up.sigma = 0.02;
      options.sensor_model = m;
    }
    state.ResumeTiming();
    benchmark::DoNotOptimize(project.import(rows, {}, options));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * rows.size()));
}

void BM_TnavImport(benchmark::State& state)
{
  tnav_import(state, true);
}

void BM_TnavImportWithoutUncertainty(benchmark::State& state)
{
  tnav_import(state, false);
}

void BM_TnavImportSurvey(benchmark::State& state)
{
  tnav_import(state, true, true);
}

// What `tnav measure --all` computes for 1e3 targets (499500 pairs, each an inverse and its
// uncertainty), through the batch path it uses (tnav::measure_all_pairs, every hardware thread),
// from opening the project to the table in memory.
void BM_MeasureAll1000(benchmark::State& state)
{
  const fs::path file = fresh_file("measure_batch.gpkg");
  {
    tnav::storage::Project project = tnav::storage::Project::create(file);
    tnav::storage::ImportOptions options;
    options.session = "bench";
    project.import(sightings(1000), {}, options);
  }
  std::size_t pairs = 0;
  for (auto _ : state)
  {
    const tnav::storage::Project project = tnav::storage::Project::open(file, tnav::storage::OpenMode::read_only);
    const auto targets = project.targets(std::nullopt);
    std::vector<tnav::Geodetic> positions;
    std::vector<tnav::EstimateErrors> shots;
    for (const auto& t : targets)
    {
      positions.push_back(t.position);
      shots.push_back(tnav::storage::row_errors(t));
    }
    const auto table = tnav::measure_all_pairs(positions, shots, {.threads = static_cast<unsigned>(state.range(0))});
    benchmark::DoNotOptimize(table.data());
    pairs = table.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * pairs));
}

// The same, pair by pair as `tnav measure` did before the batch path (one thread).
void BM_MeasureAll1000PairByPair(benchmark::State& state)
{
  const fs::path file = fresh_file("measure.gpkg");
  {
    tnav::storage::Project project = tnav::storage::Project::create(file);
    tnav::storage::ImportOptions options;
    options.session = "bench";
    project.import(sightings(1000), {}, options);
  }
  std::size_t pairs = 0;
  for (auto _ : state)
  {
    const tnav::storage::Project project = tnav::storage::Project::open(file, tnav::storage::OpenMode::read_only);
    const auto targets = project.targets(std::nullopt);
    pairs = 0;
    for (std::size_t i = 0; i < targets.size(); ++i)
    {
      for (std::size_t j = i + 1; j < targets.size(); ++j)
      {
        const tnav::Inverse inv = tnav::inverse(targets[i].position, targets[j].position);
        benchmark::DoNotOptimize(inv);
        benchmark::DoNotOptimize(tnav::measure_uncertainty(targets[i].position, targets[i].shot,
          targets[i].session_id, targets[j].position, targets[j].shot, targets[j].session_id));
        ++pairs;
      }
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * pairs));
}

BENCHMARK(BM_BareSqliteInsert)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareSqliteInsertProjectRows)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareSqliteInsertProjectRowsWithoutForeignKeys)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareSqliteInsertProjectRowsWithoutRtree)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareSqliteInsertSurveyRows)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BareSqliteInsertSurveyRowsWithoutRtree)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TnavImportWithoutUncertainty)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TnavImport)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TnavImportSurvey)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MeasureAll1000PairByPair)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_MeasureAll1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

} // namespace

int main(int argc, char** argv)
{
  std::vector<char*> args = tnav::bench::take_n_option(argc, argv, g_n);
  int n_args = static_cast<int>(args.size());
  benchmark::Initialize(&n_args, args.data());
  std::printf("method: %zu target observations per iteration into a new file on %s (journal DELETE, synchronous "
              "FULL); wall-clock time; %u hardware threads\n",
    g_n, fs::temp_directory_path().c_str(), std::thread::hardware_concurrency());
  (void)sightings(g_n);
  tnav::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double bare = reporter.rate["BM_BareSqliteInsert/real_time"];
  const double rows = reporter.rate["BM_BareSqliteInsertProjectRows/real_time"];
  const double rows_no_fk = reporter.rate["BM_BareSqliteInsertProjectRowsWithoutForeignKeys/real_time"];
  const double rows_no_rtree = reporter.rate["BM_BareSqliteInsertProjectRowsWithoutRtree/real_time"];
  const double full = reporter.rate["BM_TnavImport/real_time"];
  const double plain = reporter.rate["BM_TnavImportWithoutUncertainty/real_time"];
  const double survey = reporter.rate["BM_TnavImportSurvey/real_time"];
  const double survey_rows = reporter.rate["BM_BareSqliteInsertSurveyRows/real_time"];
  const double survey_rows_no_rtree = reporter.rate["BM_BareSqliteInsertSurveyRowsWithoutRtree/real_time"];
  const double pairs_old = reporter.rate["BM_MeasureAll1000PairByPair/iterations:1/real_time"];
  const double pairs_1 = reporter.rate["BM_MeasureAll1000/1/iterations:1/real_time"];
  const double pairs_2 = reporter.rate["BM_MeasureAll1000/2/iterations:1/real_time"];
  if (full > 0 || survey > 0)
  {
    // Each figure the run measured, and the import's ratio to each bare insert it has.
    std::printf("\nobservations per second (the median of %zu runs each):\n",
      std::max(reporter.repetitions("BM_TnavImport/real_time"), reporter.repetitions("BM_TnavImportSurvey/real_time")));
    const auto line = [](const char* what, double rate) {
      if (rate > 0)
      {
        std::printf("  %-62s %9.3g\n", what, rate);
      }
    };
    line("bare SQLite insert of the observation rows alone", bare);
    line("bare SQLite insert of the rows an import writes (R-trees by trigger)", rows);
    line("the same without the foreign keys' checks", rows_no_fk);
    line("the same rows without the R-trees (tables and indexes only)", rows_no_rtree);
    line("tnav import without uncertainty", plain);
    line("tnav import with uncertainty (what `tnav import` does)", full);
    line("bare SQLite insert of the rows a survey-shaped import writes", survey_rows);
    line("the same rows without the R-trees", survey_rows_no_rtree);
    line("tnav import, a survey's shape (200 shots a target, 10000 a set-up)", survey);
    for (const auto& [what, base] : {std::pair{"the observation rows alone", bare},
           std::pair{"the rows an import writes (R-trees by trigger)", rows},
           std::pair{"the rows without the R-trees", rows_no_rtree}})
    {
      if (base > 0)
      {
        std::printf("  import with uncertainty / bare insert of %s: %.3f\n", what, full / base);
      }
    }
    if (survey > 0 && bare > 0)
    {
      std::printf("  import of the survey's shape / bare insert of the observation rows alone: %.3f\n", survey / bare);
    }
    for (const auto& [what, base] : {std::pair{"the rows it writes (R-trees by trigger)", survey_rows},
           std::pair{"the rows it writes without the R-trees", survey_rows_no_rtree}})
    {
      if (survey > 0 && base > 0)
      {
        std::printf("  import of the survey's shape / bare insert of %s: %.3f\n", what, survey / base);
      }
    }
  }
  if (pairs_1 > 0)
  {
    std::printf("measure --all, 1000 targets (open, read, 499500 pairs): batch path %.3g pairs per second on 1 thread "
                "(%.2f s), %.3g on 2 (%.2f s, x%.2f); pair by pair %.3g (%.2f s); batch / pair by pair x%.2f\n",
      pairs_1, 499500.0 / pairs_1, pairs_2, 499500.0 / pairs_2, pairs_2 / pairs_1, pairs_old, 499500.0 / pairs_old,
      pairs_1 / pairs_old);
  }
  fs::remove_all(fs::temp_directory_path() / ("tnav_bench_import_" + std::to_string(::getpid())));
  benchmark::Shutdown();
  return 0;
}
