#pragma once
/// @file
/// What the project file's tests share: a fixture with a temporary directory of its own, raw SQL
/// access as another client has it, a small survey, and the fixtures of the older schemas.

#include <tnav/core/types.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/storage/project.hpp>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

namespace tnav::storage::test_support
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

inline tnav::Sighting sighting(std::string name, double heading, double range, std::size_t line,
  tnav::SightingKind kind = tnav::SightingKind::target)
{
  tnav::Sighting s;
  s.name = std::move(name);
  s.kind = kind;
  s.line = line;
  s.observation = {1.8e9 + static_cast<double>(line), {45, 126, 200}, {heading, 2, 0}, range};
  return s;
}

inline std::vector<tnav::Sighting> survey()
{
  return {sighting("T1", 30, 1000, 2), sighting("T2", 120, 850, 3),
    sighting("R1", 200, 400, 4, tnav::SightingKind::reference)};
}

inline std::vector<tnav::ReferencePoint> references()
{
  return {{"R1", {44.9966, 125.9984, 203.5}, 0.05}};
}

inline tnav::storage::ImportOptions options(const std::string& session = "s1")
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
inline void load_fixture(int version, const fs::path& file)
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
inline void expect_same_position(const tnav::Geodetic& a, const tnav::Geodetic& b)
{
  EXPECT_NEAR(a.lat, b.lat, 1e-12);
  EXPECT_NEAR(a.lon, b.lon, 1e-12);
  EXPECT_NEAR(a.h, b.h, 1e-8);
}

} // namespace tnav::storage::test_support
