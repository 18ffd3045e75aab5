// tnav push and tnav pull: a project's tables in a PostgreSQL/PostGIS schema through libpq, and
// back through a project file of their own (storage write_tables, Project::record) into merge.

#include <tnav/ops/merge.hpp>
#include <tnav/ops/pg.hpp>

#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <libpq-fe.h>

#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <span>
#include <stdexcept>
#include <system_error>

namespace tnav::ops
{
namespace
{

// A table pushed, with its key in a project.
struct PushedLayer
{
  std::string_view table;
  std::vector<std::string_view> key;
};

// In an order the project file's foreign keys allow (pull writes them back in it).
const std::vector<PushedLayer>& layers()
{
  static const std::vector<PushedLayer> all = {
    {"sessions", {"id"}},
    {"calibrations", {"id"}},
    {"observations", {"id"}},
    {"deletions", {"id"}},
    {"reference_points", {"session_id", "name"}},
    {"observer_positions", {"observation_id"}},
    {"shots", {"observation_id"}},
    {"targets", {"session_id", "name"}},
    {"tracks", {"session_id", "name"}},
    {"stations", {"session_id", "station"}},
  };
  return all;
}

// What `Project::record` reads of a session: the tables a pull writes back.
constexpr std::array<std::string_view, 6> kRecordTables = {
  "sessions", "calibrations", "observations", "deletions", "reference_points", "shots"};

std::string ident(std::string_view name)
{
  std::string out = "\"";
  for (const char c : name)
  {
    out += c;
    if (c == '"')
    {
      out += '"';
    }
  }
  return out + "\"";
}

bool is_geometry(const std::string& type)
{
  return type == "POINT" || type == "LINESTRING";
}

// The PostgreSQL type of a column of the project file.
std::string pg_type(const std::string& type)
{
  if (type == "INTEGER")
  {
    return "bigint";
  }
  if (type == "DOUBLE" || type == "REAL")
  {
    return "double precision";
  }
  if (type == "BOOLEAN")
  {
    return "boolean";
  }
  if (type == "POINT")
  {
    return "geometry(PointZ, 4979)";
  }
  if (type == "LINESTRING")
  {
    return "geometry(LineStringZ, 4979)";
  }
  return "text"; // TEXT, DATETIME (the file's ISO 8601 text)
}

// A staged text value of column `c` cast to its type.
std::string cast(const storage::Project::Column& c, std::string_view from)
{
  const std::string value = fmt::format("{}.{}", from, ident(c.name));
  if (is_geometry(c.type))
  {
    return fmt::format("ST_SetSRID(ST_GeomFromWKB(decode({}, 'hex')), 4979)", value);
  }
  const std::string type = pg_type(c.type);
  return type == "text" ? value : fmt::format("{}::{}", value, type);
}

struct ResultFree
{
  void operator()(PGresult* r) const { PQclear(r); }
};
using Result = std::unique_ptr<PGresult, ResultFree>;

std::int64_t affected(const Result& r)
{
  return std::strtoll(PQcmdTuples(r.get()), nullptr, 10);
}

// A connection string as messages show it: a password in it masked.
std::string masked(std::string target)
{
  for (std::size_t at = target.find("password="); at != std::string::npos; at = target.find("password=", at + 1))
  {
    const std::size_t from = at + 9;
    const std::size_t to = target.find(' ', from);
    target.replace(from, (to == std::string::npos ? target.size() : to) - from, "***");
  }
  const std::size_t scheme = target.find("://");
  const std::size_t at = target.find('@');
  if (scheme != std::string::npos && at != std::string::npos && at > scheme)
  {
    const std::size_t colon = target.find(':', scheme + 3);
    if (colon != std::string::npos && colon < at)
    {
      target.replace(colon + 1, at - colon - 1, "***");
    }
  }
  return target;
}

// One libpq connection; every failure a tnav::Error naming the database and what was being done.
class Database
{
public:
  explicit Database(const std::string& target)
    : label_(masked(target))
  {
    if (target.rfind("PG:", 0) != 0 || target.size() == 3)
    {
      throw UsageError(fmt::format("{} is not a PostgreSQL connection (expected PG:CONNINFO, e.g. "
                                   "'PG:host=/run/postgresql dbname=survey' or 'PG:postgresql://host/survey')",
        quoted_value(target)));
    }
    const std::string conninfo = target.substr(3);
    // Keywords in order: the connection string's own values override the defaults before it.
    const std::array<const char*, 4> keys = {"connect_timeout", "fallback_application_name", "dbname", nullptr};
    const std::array<const char*, 4> values = {"10", "tnav", conninfo.c_str(), nullptr};
    conn_ = PQconnectdbParams(keys.data(), values.data(), 1);
    if (conn_ == nullptr || PQstatus(conn_) != CONNECTION_OK)
    {
      const std::string why = conn_ != nullptr ? message() : std::string("out of memory");
      PQfinish(conn_);
      conn_ = nullptr;
      throw Error(fmt::format("{}: cannot connect: {} (expected a reachable PostgreSQL server and a valid connection "
                              "string after PG:)",
        label_, why));
    }
    exec("SET client_min_messages = warning", "setting up the session");
    exec("SET extra_float_digits = 3", "setting up the session");
  }
  ~Database() { PQfinish(conn_); }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  Result exec(const std::string& sql, std::string_view doing, const std::vector<std::string>& params = {})
  {
    std::vector<const char*> values;
    values.reserve(params.size());
    for (const std::string& p : params)
    {
      values.push_back(p.c_str());
    }
    Result r(PQexecParams(
      conn_, sql.c_str(), static_cast<int>(values.size()), nullptr, values.data(), nullptr, nullptr, 0));
    const ExecStatusType status = PQresultStatus(r.get());
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK)
    {
      fail(doing);
    }
    return r;
  }

  void copy_begin(const std::string& sql, std::string_view doing)
  {
    const Result r(PQexec(conn_, sql.c_str()));
    if (PQresultStatus(r.get()) != PGRES_COPY_IN)
    {
      fail(doing);
    }
  }
  void copy_data(const std::string& data, std::string_view doing)
  {
    if (!data.empty() && PQputCopyData(conn_, data.data(), static_cast<int>(data.size())) != 1)
    {
      fail(doing);
    }
  }
  void copy_end(std::string_view doing)
  {
    if (PQputCopyEnd(conn_, nullptr) != 1)
    {
      fail(doing);
    }
    bool failed = false;
    while (const Result r{PQgetResult(conn_)})
    {
      failed = failed || PQresultStatus(r.get()) != PGRES_COMMAND_OK;
    }
    if (failed)
    {
      fail(doing);
    }
  }
  [[nodiscard]] const std::string& label() const { return label_; }

private:
  [[nodiscard]] std::string message() const
  {
    std::string m = PQerrorMessage(conn_);
    while (!m.empty() && (m.back() == '\n' || m.back() == ' '))
    {
      m.pop_back();
    }
    std::replace(m.begin(), m.end(), '\n', ' ');
    return m;
  }
  [[noreturn]] void fail(std::string_view doing) const
  {
    throw Error(fmt::format("{}: {} failed: {}", label_, doing, message()));
  }

  std::string label_;
  PGconn* conn_ = nullptr;
};

// A value in COPY's text format.
void append_copy_value(std::string& line, const std::optional<std::string>& value)
{
  if (!value)
  {
    line += "\\N";
    return;
  }
  for (const char c : *value)
  {
    switch (c)
    {
    case '\\':
      line += "\\\\";
      break;
    case '\t':
      line += "\\t";
      break;
    case '\n':
      line += "\\n";
      break;
    case '\r':
      line += "\\r";
      break;
    default:
      line += c;
    }
  }
}

const PushedLayer& layer_of(std::string_view table)
{
  for (const PushedLayer& l : layers())
  {
    if (l.table == table)
    {
      return l;
    }
  }
  throw std::logic_error("not a pushed table");
}

bool is_key(const PushedLayer& l, std::string_view column)
{
  return std::find(l.key.begin(), l.key.end(), column) != l.key.end();
}

// The schema, its tables, columns and indexes, made where missing, under a lock of its own
// (CREATE ... IF NOT EXISTS alone races between first pushes). With nothing missing, no DDL runs,
// so no table lock is taken and pushes of other projects are not waited for.
void ensure_schema(Database& db, const storage::Project& project, const std::string& schema)
{
  const std::string s = ident(schema);
  db.exec("BEGIN", "beginning");
  db.exec("SELECT pg_advisory_xact_lock(hashtext('tnav schema ' || $1))", "waiting for the schema lock", {schema});
  std::set<std::pair<std::string, std::string>> have;
  {
    const Result r = db.exec("SELECT table_name, column_name FROM information_schema.columns WHERE table_schema = $1",
      "reading the schema", {schema});
    for (int i = 0; i < PQntuples(r.get()); ++i)
    {
      have.emplace(PQgetvalue(r.get(), i, 0), PQgetvalue(r.get(), i, 1));
    }
  }
  const auto has_table = [&](std::string_view table) {
    const auto it = have.lower_bound({std::string(table), std::string()});
    return it != have.end() && it->first == table;
  };
  if (PQntuples(db.exec("SELECT 1 FROM pg_extension WHERE extname = 'postgis'", "looking for PostGIS").get()) == 0)
  {
    db.exec("CREATE EXTENSION IF NOT EXISTS postgis", "creating the PostGIS extension (expected a database where "
                                                      "PostGIS is installed, or a role that may create it)");
  }
  db.exec(fmt::format("CREATE SCHEMA IF NOT EXISTS {}", s), "creating the schema");
  if (!has_table("projects"))
  {
    db.exec(fmt::format("CREATE TABLE {}.projects (project_id text PRIMARY KEY, file text NOT NULL, title text, "
                        "schema_version integer NOT NULL, pushed timestamptz NOT NULL DEFAULT now())",
              s),
      "creating the table projects");
  }
  for (const PushedLayer& l : layers())
  {
    const std::vector<storage::Project::Column> columns = project.columns(l.table);
    const std::string t = fmt::format("{}.{}", s, ident(l.table));
    if (!has_table(l.table))
    {
      std::string list = fmt::format("project_id text NOT NULL REFERENCES {}.projects(project_id)", s);
      std::string key = "project_id";
      for (const storage::Project::Column& c : columns)
      {
        list += fmt::format(", {} {}{}", ident(c.name), pg_type(c.type), is_key(l, c.name) ? " NOT NULL" : "");
      }
      for (const std::string_view k : l.key)
      {
        key += ", " + ident(k);
      }
      db.exec(fmt::format("CREATE TABLE {} ({}, PRIMARY KEY ({}))", t, list, key),
        fmt::format("creating the table {}", l.table));
      for (const storage::Project::Column& c : columns)
      {
        if (is_geometry(c.type))
        {
          db.exec(fmt::format("CREATE INDEX {} ON {} USING GIST ({})", ident(fmt::format("{}_{}_gist", l.table, c.name)),
                    t, ident(c.name)),
            fmt::format("creating the spatial index of {}", l.table));
        }
      }
      continue;
    }
    // A table an older tnav made: the columns added since.
    for (const storage::Project::Column& c : columns)
    {
      if (!have.contains({std::string(l.table), c.name}))
      {
        db.exec(fmt::format("ALTER TABLE {} ADD COLUMN IF NOT EXISTS {} {}", t, ident(c.name), pg_type(c.type)),
          fmt::format("adding the column {} to {}", c.name, l.table));
      }
    }
  }
  db.exec("COMMIT", "committing the schema");
}

// Upserts the staged rows of one table (`stage`, every column text) into the schema's table and
// removes the project's rows that are not staged.
PushedTable upsert(Database& db, const std::string& schema, const std::string& project_id, const std::string& file,
  const PushedLayer& l, std::span<const storage::Project::Column> columns, std::int64_t rows)
{
  const std::string t = fmt::format("{}.{}", ident(schema), ident(l.table));
  std::string names = "project_id";
  std::string values = "$1";
  std::string set;
  std::string old_values;
  std::string new_values;
  std::string match = "t.project_id = $1";
  for (const storage::Project::Column& c : columns)
  {
    names += ", " + ident(c.name);
    values += ", " + cast(c, "s");
    if (is_key(l, c.name))
    {
      match += fmt::format(" AND t.{} = {}", ident(c.name), cast(c, "s"));
    }
    else
    {
      set += fmt::format("{}{} = EXCLUDED.{}", set.empty() ? "" : ", ", ident(c.name), ident(c.name));
      old_values += fmt::format("{}t.{}", old_values.empty() ? "" : ", ", ident(c.name));
      new_values += fmt::format("{}EXCLUDED.{}", new_values.empty() ? "" : ", ", ident(c.name));
    }
  }
  std::string key = "project_id";
  for (const std::string_view k : l.key)
  {
    key += ", " + ident(k);
  }
  if (l.table == "observations")
  {
    // Observations are never changed: one that differs under the same id is another survey's.
    std::string differ;
    for (const storage::Project::Column& c : columns)
    {
      differ += fmt::format("{}t.{} IS DISTINCT FROM {}", differ.empty() ? "" : " OR ", ident(c.name), cast(c, "s"));
    }
    const Result r = db.exec(fmt::format("SELECT s.id FROM stage s JOIN {} t ON {} WHERE {} LIMIT 1", t, match, differ),
      "comparing the observations", {project_id});
    if (PQntuples(r.get()) > 0)
    {
      throw Error(fmt::format("{}: observation {} of {} differs from the one pushed under its project id {} "
                              "(expected the same project: a copy of a project file surveyed on its own keeps the "
                              "original's id, so push it after `tnav merge` into a new file); nothing was pushed",
        db.label(), PQgetvalue(r.get(), 0, 0), file, project_id));
    }
  }
  PushedTable pushed{std::string(l.table), rows, 0, 0};
  const std::string conflict =
    set.empty() ? std::string("DO NOTHING")
                : fmt::format("DO UPDATE SET {} WHERE ({}) IS DISTINCT FROM ({})", set, old_values, new_values);
  pushed.written = affected(db.exec(
    fmt::format("INSERT INTO {} AS t ({}) SELECT {} FROM stage s ON CONFLICT ({}) {}", t, names, values, key, conflict),
    fmt::format("writing {}", l.table), {project_id}));
  pushed.removed = affected(
    db.exec(fmt::format("DELETE FROM {} t WHERE t.project_id = $1 AND NOT EXISTS (SELECT 1 FROM stage s WHERE {})", t,
              match),
      fmt::format("removing from {} what the file no longer has", l.table), {project_id}));
  db.exec("DROP TABLE stage", "dropping the staging table");
  return pushed;
}

// A temporary folder, removed with what is in it.
class TempDir
{
public:
  TempDir()
  {
    std::string pattern = (std::filesystem::temp_directory_path() / "tnav-pull.XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
    {
      throw Error(fmt::format("cannot make a temporary folder {}: {}", pattern,
        std::error_code(errno, std::generic_category()).message()));
    }
    path_ = pattern;
  }
  ~TempDir()
  {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
};

} // namespace

bool PushReport::changed() const
{
  return std::any_of(tables.begin(), tables.end(), [](const PushedTable& t) { return t.written + t.removed > 0; });
}

PushReport push_project(const std::filesystem::path& file, const std::string& target, const std::string& schema)
{
  // A file that is not a tnav project is refused here, by its name; one of an older schema is
  // migrated (the tables pushed have the current columns), one without an id given one.
  std::optional<storage::Project> project(storage::Project::open(file, storage::OpenMode::read_only));
  if (project->schema_version() < storage::kSchemaVersion || !project->project_id())
  {
    project.reset();
    project.emplace(storage::Project::open(file, storage::OpenMode::read_write));
  }
  PushReport report;
  report.project_id = project->ensure_project_id();
  Database db(target);
  ensure_schema(db, *project, schema);
  const std::string s = ident(schema);
  db.exec("BEGIN", "beginning the push");
  db.exec("SELECT pg_advisory_xact_lock(hashtext('tnav project ' || $1))", "waiting for the project's lock",
    {report.project_id});
  const bool new_project =
    affected(db.exec(fmt::format("INSERT INTO {}.projects (project_id, file, title, schema_version) VALUES ($1, $2, "
                                 "$3, $4) ON CONFLICT (project_id) DO UPDATE SET file = EXCLUDED.file, title = "
                                 "EXCLUDED.title, schema_version = EXCLUDED.schema_version WHERE (projects.file, "
                                 "projects.title, projects.schema_version) IS DISTINCT FROM (EXCLUDED.file, "
                                 "EXCLUDED.title, EXCLUDED.schema_version)",
                       s),
      "recording the project",
      {report.project_id, file.filename().string(), project->title(), std::to_string(project->schema_version())})) > 0;
  std::vector<storage::Project::Column> columns;
  std::string table;
  std::string buffer;
  std::int64_t rows = 0;
  const auto finish = [&] {
    if (table.empty())
    {
      return;
    }
    db.copy_data(buffer, fmt::format("sending the rows of {}", table));
    buffer.clear();
    db.copy_end(fmt::format("sending the rows of {}", table));
    report.tables.push_back(upsert(db, schema, report.project_id, file.string(), layer_of(table), columns, rows));
    table.clear();
  };
  std::vector<std::string_view> tables;
  for (const PushedLayer& l : layers())
  {
    tables.push_back(l.table);
  }
  project->read_tables(
    tables,
    [&](std::string_view next, std::span<const storage::Project::Column> cols) {
      finish();
      table = next;
      columns.assign(cols.begin(), cols.end());
      rows = 0;
      std::string staged;
      for (const storage::Project::Column& c : columns)
      {
        staged += fmt::format("{}{} text", staged.empty() ? "" : ", ", ident(c.name));
      }
      db.exec(fmt::format("CREATE TEMP TABLE stage ({})", staged), "staging");
      db.copy_begin("COPY stage FROM STDIN", fmt::format("sending the rows of {}", table));
    },
    [&](std::span<const std::optional<std::string>> values) {
      for (std::size_t i = 0; i < values.size(); ++i)
      {
        if (i > 0)
        {
          buffer += '\t';
        }
        append_copy_value(buffer, values[i]);
      }
      buffer += '\n';
      ++rows;
      if (buffer.size() > (std::size_t{1} << 20))
      {
        db.copy_data(buffer, fmt::format("sending the rows of {}", table));
        buffer.clear();
      }
    });
  finish();
  if (new_project || report.changed())
  {
    db.exec(fmt::format("UPDATE {}.projects SET pushed = now() WHERE project_id = $1", s), "recording the push",
      {report.project_id});
  }
  db.exec("COMMIT", "committing the push");
  return report;
}

storage::MergePlan pull_projects(const std::string& source, const std::filesystem::path& out, const PullOptions& options)
{
  Database db(source);
  const std::string s = ident(options.schema);
  db.exec("BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY", "beginning");
  if (PQntuples(db.exec("SELECT 1 FROM pg_tables WHERE schemaname = $1 AND tablename = 'projects'",
                  "looking for the schema", {options.schema})
                  .get()) == 0)
  {
    throw Error(fmt::format("{}: no tnav schema {} (expected a database that tnav push wrote to)", db.label(),
      quoted_value(options.schema)));
  }
  // The columns the database has of each table (an older tnav's lack some: read as NULL).
  std::set<std::pair<std::string, std::string>> have;
  {
    const Result r = db.exec("SELECT table_name, column_name FROM information_schema.columns WHERE table_schema = $1",
      "reading the schema", {options.schema});
    for (int i = 0; i < PQntuples(r.get()); ++i)
    {
      have.emplace(PQgetvalue(r.get(), i, 0), PQgetvalue(r.get(), i, 1));
    }
  }
  const Result projects = db.exec(fmt::format("SELECT project_id, file FROM {}.projects WHERE $1 = '' OR project_id = "
                                              "$1 ORDER BY file, project_id",
                                    s),
    "reading the projects", {options.project.value_or("")});
  if (options.project && PQntuples(projects.get()) == 0)
  {
    throw Error(fmt::format("{}: no project {} was pushed to schema {} (expected a project id that tnav push printed)",
      db.label(), quoted_value(*options.project), quoted_value(options.schema)));
  }
  std::vector<std::unique_ptr<TempDir>> folders;
  std::vector<storage::MergeSource> sources;
  std::set<std::string> pushed_names;
  for (int p = 0; p < PQntuples(projects.get()); ++p)
  {
    const std::string id = PQgetvalue(projects.get(), p, 0);
    const std::string file = PQgetvalue(projects.get(), p, 1);
    const Result sessions = db.exec(fmt::format("SELECT id, name FROM {}.sessions WHERE project_id = $1 ORDER BY id", s),
      "reading the sessions", {id});
    std::string ids;
    for (int k = 0; k < PQntuples(sessions.get()); ++k)
    {
      const std::string name = PQgetvalue(sessions.get(), k, 1);
      pushed_names.insert(name);
      if (!options.session || name == *options.session)
      {
        ids += fmt::format("{}{}", ids.empty() ? "" : ",", PQgetvalue(sessions.get(), k, 0));
      }
    }
    if (ids.empty())
    {
      continue;
    }
    const std::string selected = "{" + ids + "}";
    folders.push_back(std::make_unique<TempDir>());
    const std::filesystem::path staged = folders.back()->path() / std::filesystem::path(file).filename();
    storage::Project copy = storage::Project::create(staged);
    copy.write_tables(kRecordTables, [&](std::string_view table, std::span<const storage::Project::Column> columns,
                                       const storage::Project::RowSink& row) {
      std::string list;
      for (const storage::Project::Column& c : columns)
      {
        const std::string column = !have.contains({std::string(table), c.name}) ? std::string("NULL")
                                   : is_geometry(c.type) ? fmt::format("encode(ST_AsBinary({}), 'hex')", ident(c.name))
                                                         : ident(c.name);
        list += (list.empty() ? "" : ", ") + column;
      }
      const Result r = db.exec(fmt::format("SELECT {} FROM {}.{} WHERE project_id = $1 AND {} = ANY($2::bigint[]) "
                                           "ORDER BY {}",
                                 list, s, ident(table), table == "sessions" ? "id" : "session_id",
                                 ident(columns.front().name)),
        fmt::format("reading {}", table), {id, selected});
      std::vector<std::optional<std::string>> values(columns.size());
      for (int i = 0; i < PQntuples(r.get()); ++i)
      {
        for (std::size_t c = 0; c < columns.size(); ++c)
        {
          const int k = static_cast<int>(c);
          values[c] = PQgetisnull(r.get(), i, k) != 0 ? std::nullopt
                                                       : std::optional<std::string>(PQgetvalue(r.get(), i, k));
        }
        row(values);
      }
    });
    storage::MergeSource src{fmt::format("{} (project {}, pushed from {})", db.label(), id, file),
      std::filesystem::path(file).stem().string(), {}, copy.crs()};
    for (const storage::SessionInfo& info : copy.sessions())
    {
      src.sessions.push_back(copy.record(info.name));
    }
    sources.push_back(std::move(src));
  }
  db.exec("COMMIT", "ending the read");
  if (sources.empty())
  {
    std::string names;
    for (const std::string& n : pushed_names)
    {
      names += (names.empty() ? "" : ", ") + quoted_value(n);
    }
    throw Error(options.session
                  ? fmt::format("{}: no session {} was pushed to schema {} (expected one of: {})", db.label(),
                      quoted_value(*options.session), quoted_value(options.schema), names.empty() ? "none" : names)
                  : fmt::format("{}: no session was pushed to schema {}; nothing to pull", db.label(),
                      quoted_value(options.schema)));
  }
  return merge_sources(out, sources);
}

} // namespace tnav::ops
