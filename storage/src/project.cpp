// The Project: create, open (checks, migrations), the queries, calibrations, undo and rename.
// Import is in import.cpp, the targets' derivation in derive.cpp (project_impl.hpp lists them).

#include "project_impl.hpp"
#include "create_beside.hpp"
#include "schema_guard.hpp"

#include <tnav/core/geodesy.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <memory>

namespace tnav::storage
{

using detail::Connection;
using detail::kObservationColumns;
using detail::read_calibration;
using detail::read_observation;
using detail::read_sensor_values;
using detail::Statement;
using detail::Transaction;

namespace
{

constexpr std::int64_t kGpkgApplicationId = 0x47504B47; // 'GPKG'
constexpr int kBusyTimeoutMs = 30000;

} // namespace

namespace detail
{

Observation read_observation(const Statement& s, int first)
{
  Observation o;
  o.time = s.column_double(first);
  o.observer = {s.column_double(first + 1), s.column_double(first + 2), s.column_double(first + 3)};
  o.attitude = {s.column_double(first + 4), s.column_double(first + 5), s.column_double(first + 6)};
  o.range = s.column_double(first + 7);
  return o;
}

std::string reported_column_list()
{
  std::string out;
  for (const std::string_view column : detail::kReportedSigmaColumns)
  {
    out += fmt::format("{}{}", out.empty() ? "" : ", ", column);
  }
  return out;
}

ShotSigma read_reported(const Statement& s, int first)
{
  const auto value = [&](int k) { return s.column_optional_double(first + k).value_or(std::nan("")); };
  return {value(0), value(1), value(2), value(3), value(4)};
}

Calibration read_calibration(const Statement& s, int first)
{
  Calibration c;
  c.heading_bias = s.column_double(first);
  c.pitch_bias = s.column_double(first + 1);
  c.range_scale = s.column_double(first + 2);
  c.observer_offset_enu = Vector3(s.column_double(first + 3), s.column_double(first + 4), s.column_double(first + 5));
  return c;
}

std::array<double, 14> read_sensor_values(const Statement& s, int first)
{
  std::array<double, 14> v{};
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    v[i] = s.column_double(first + static_cast<int>(i));
  }
  return v;
}

} // namespace detail

Project::Impl::Impl(const std::filesystem::path& path, int flags, bool ro)
  : db(path.string(), flags)
  , file(path)
  , read_only(ro)
{
  sqlite3_busy_timeout(db.handle(), kBusyTimeoutMs);
  detail::register_sql_functions(db);
  db.exec("PRAGMA foreign_keys = ON", "enabling foreign keys");
  // SQLite's default page cache (2 MiB): a larger one kept an import from spilling to the file
  // (and so from taking the exclusive lock) before its commit, but made it slower (the pages of
  // a small cache stay in memory already touched: 1.2x for 2e5 observations, tnav_bench_import),
  // and readers wait through the busy timeout either way.
}

void Project::Impl::set_write_pragmas()
{
  // Rollback journal, fully synced: a crash at any moment leaves the old or the new state, and a
  // closed project is one self-contained file (no -wal/-shm beside it). See docs/user-guide.md.
  db.exec("PRAGMA journal_mode = DELETE; PRAGMA synchronous = FULL", "setting the journal mode");
}

void Project::Impl::check_writable() const
{
  if (read_only)
  {
    throw StorageError(fmt::format("{}: the project is open read-only (expected a read-write open)", where()));
  }
}

std::int64_t Project::Impl::session_id(const std::string& name) const
{
  Statement s = db.prepare("SELECT id FROM sessions WHERE name = ?");
  s.bind(1, name);
  if (s.step())
  {
    return s.column_int(0);
  }
  std::string names;
  Statement all = db.prepare("SELECT name FROM sessions ORDER BY id");
  while (all.step())
  {
    names += (names.empty() ? "'" : ", '") + all.column_text(0) + "'";
  }
  throw StorageError(fmt::format("{}: no session named '{}' (expected one of: {})", where(), name,
    names.empty() ? "none, the project has no sessions yet" : names));
}

Geodetic Project::Impl::session_origin(std::int64_t id) const
{
  Statement s = db.prepare("SELECT origin_lat, origin_lon, origin_h FROM sessions WHERE id = ?");
  s.bind(1, id);
  s.step();
  return {s.column_double(0), s.column_double(1), s.column_double(2)};
}

std::optional<ActiveCalibration> Project::Impl::active(std::int64_t session) const
{
  Statement s = db.prepare("SELECT id, heading_bias_deg, pitch_bias_deg, range_scale, offset_e_m, offset_n_m, "
                           "offset_u_m FROM calibrations WHERE session_id = ? AND active ORDER BY id DESC LIMIT 1");
  s.bind(1, session);
  if (s.step())
  {
    std::pair<std::int64_t, Calibration> out{s.column_int(0), read_calibration(s, 1)};
    read_calibration_report(out.first, out.second);
    return out;
  }
  return std::nullopt;
}

std::vector<BiasEstimate> Project::Impl::calibration_track(std::int64_t id) const
{
  // A tracked calibration keeps its epochs in its report (no column of its own): SQLite's JSON
  // functions read them back.
  Statement method = db.prepare("SELECT method FROM calibrations WHERE id = ?");
  method.bind(1, id);
  if (!method.step() || method.column_text(0) != "track")
  {
    return {};
  }
  Statement s = db.prepare("SELECT json_extract(e.value, '$.time'), json_extract(e.value, '$.heading_bias_deg'), "
                           "json_extract(e.value, '$.pitch_bias_deg'), json_extract(e.value, '$.heading_sigma_deg'), "
                           "json_extract(e.value, '$.pitch_sigma_deg') FROM calibrations c, "
                           "json_each(c.report_json, '$.track') e WHERE c.id = ? AND json_valid(c.report_json) "
                           "ORDER BY e.key");
  s.bind(1, id);
  std::vector<BiasEstimate> track;
  while (s.step())
  {
    BiasEstimate e;
    double* fields[] = {&e.time, &e.heading_bias_deg, &e.pitch_bias_deg, &e.heading_sigma_deg, &e.pitch_sigma_deg};
    for (int k = 0; k < 5; ++k)
    {
      const std::optional<double> v = s.column_optional_double(k);
      if (!v || !std::isfinite(*v) || (k >= 3 && *v < 0) || (k == 0 && !track.empty() && *v < track.back().time))
      {
        throw StorageError(fmt::format("{}: calibration {} (method track) has a bad bias epoch {} in its report "
                                       "(expected time, heading_bias_deg, pitch_bias_deg, heading_sigma_deg, "
                                       "pitch_sigma_deg, finite, sigmas >= 0, in time order)",
          where(), id, track.size() + 1));
      }
      *fields[k] = *v;
    }
    track.push_back(e);
  }
  if (track.empty())
  {
    throw StorageError(fmt::format("{}: calibration {} (method track) has no bias epochs in its report (expected "
                                   "a 'track' array; calibrate the session again)",
      where(), id));
  }
  return track;
}

std::vector<StationCalibration> Project::Impl::calibration_stations(std::int64_t id) const
{
  // Like the track's epochs, a calibration's set-ups live in its report.
  Statement s = db.prepare("SELECT json_extract(e.value, '$.station'), json_extract(e.value, '$.heading_bias_deg'), "
                           "json_extract(e.value, '$.pitch_bias_deg'), json_extract(e.value, '$.range_scale'), "
                           "json_extract(e.value, '$.observer_offset_enu_m[0]'), "
                           "json_extract(e.value, '$.observer_offset_enu_m[1]'), "
                           "json_extract(e.value, '$.observer_offset_enu_m[2]'), e.key FROM calibrations c, "
                           "json_each(c.report_json, '$.station_calibrations') e WHERE c.id = ? AND json_valid(c.report_json) "
                           "ORDER BY e.key");
  s.bind(1, id);
  Statement sigmas = db.prepare("SELECT g.key, g.value FROM calibrations c, json_each(c.report_json, "
                                "'$.station_calibrations[' || ? || '].sigmas') g WHERE c.id = ? ORDER BY g.id");
  std::vector<StationCalibration> out;
  while (s.step())
  {
    StationCalibration st;
    std::array<double, 6> v{};
    for (int k = 0; k < 6; ++k)
    {
      const std::optional<double> x = s.column_optional_double(k + 1);
      if (!x || !std::isfinite(*x) || (k == 2 && *x <= 0))
      {
        throw StorageError(fmt::format("{}: calibration {} has a bad set-up {} in its report (expected station, "
                                       "heading_bias_deg, pitch_bias_deg, range_scale > 0 and observer_offset_enu_m "
                                       "[e, n, u], finite)",
          where(), id, out.size() + 1));
      }
      v[static_cast<std::size_t>(k)] = *x;
    }
    st.station = s.column_optional_int(0).value_or(0);
    st.heading_bias = v[0];
    st.pitch_bias = v[1];
    st.range_scale = v[2];
    st.observer_offset_enu = Vector3(v[3], v[4], v[5]);
    sigmas.bind(1, s.column_int(7)).bind(2, id);
    while (sigmas.step())
    {
      const std::optional<double> x = sigmas.column_optional_double(1);
      if (!x || !std::isfinite(*x) || *x < 0)
      {
        throw StorageError(fmt::format("{}: calibration {} has a bad 1-sigma '{}' of set-up {} in its report "
                                       "(expected a number >= 0)",
          where(), id, sigmas.column_text(0), st.station));
      }
      st.sigmas.emplace_back(sigmas.column_text(0), *x);
    }
    sigmas.reset();
    out.push_back(std::move(st));
  }
  std::ranges::sort(out, {}, &StationCalibration::station);
  return out;
}

void Project::Impl::read_calibration_report(std::int64_t id, Calibration& c) const
{
  c.track = calibration_track(id);
  c.stations = calibration_stations(id);
}

SensorModel Project::Impl::session_model(std::int64_t id) const
{
  if (schema < 3)
  {
    return SensorModel::paper();
  }
  Statement s = db.prepare(fmt::format("SELECT {}, {} IS NULL FROM sessions WHERE id = ?",
    detail::sensor_column_list(), fmt::format("coalesce({})", detail::sensor_column_list())));
  s.bind(1, id);
  if (!s.step() || s.column_int(14) != 0)
  {
    return SensorModel::paper();
  }
  return detail::sensor_model_of(read_sensor_values(s, 0));
}

std::optional<SensorModel> Project::Impl::calibration_model(std::int64_t id) const
{
  if (schema < 3)
  {
    return std::nullopt;
  }
  Statement s = db.prepare(fmt::format("SELECT {}, {} IS NULL FROM calibrations WHERE id = ?",
    detail::sensor_column_list(), fmt::format("coalesce({})", detail::sensor_column_list())));
  s.bind(1, id);
  if (!s.step() || s.column_int(14) != 0)
  {
    return std::nullopt;
  }
  return detail::sensor_model_of(read_sensor_values(s, 0));
}

SessionModels Project::Impl::session_models(std::int64_t session, const std::optional<ActiveCalibration>& cal) const
{
  SessionModels m;
  m.imported = session_model(session);
  if (cal)
  {
    m.calibration = cal->second;
    m.calibrated = calibration_model(cal->first);
  }
  return m;
}

Project::Project(std::unique_ptr<Impl> impl)
  : impl_(std::move(impl))
{
}

Project::~Project() = default;
Project::Project(Project&&) noexcept = default;
Project& Project::operator=(Project&&) noexcept = default;

const std::filesystem::path& Project::file() const
{
  return impl_->file;
}

std::string Project::title() const
{
  return impl_->db.query_text("SELECT value FROM app_meta WHERE key = 'name'").value_or("");
}

int Project::schema_version() const
{
  return impl_->schema;
}

Project Project::create(const std::filesystem::path& file, const CreateOptions& options,
  const std::optional<ProjectCrs>& crs)
{
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(file, ec)))
  {
    throw StorageError(fmt::format("{}: the file already exists (expected a new file name)", file.string()));
  }
  // Built beside under a name of its own, then renamed into place without replacing anything: a
  // crash or a kill part way leaves at most that other file, never a FILE that 'new' then refuses
  // and nothing opens.
  const std::filesystem::path building = detail::create_beside(file);
  try
  {
    auto impl = std::make_unique<Impl>(building, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, false);
    Connection& db = impl->db;
    db.exec(fmt::format("PRAGMA application_id = {}; PRAGMA user_version = 10300", kGpkgApplicationId),
      "writing the GeoPackage header");
    impl->set_write_pragmas();
    Transaction tx(db);
    detail::migrate(db, 0);
    db.prepare("INSERT INTO app_meta (key, value) VALUES ('name', ?)").bind(1, options.name).run();
    if (crs)
    {
      detail::write_project_crs(db, crs); // the project's CRS: before the file is renamed into place
    }
    tx.commit();
  }
  catch (const StorageError& e)
  {
    std::filesystem::remove(building, ec);
    std::filesystem::remove(building.string() + "-journal", ec);
    // The messages name the file asked for, not the one built beside it.
    std::string message = e.what();
    for (std::size_t at = message.find(building.string()); at != std::string::npos;
         at = message.find(building.string(), at))
    {
      message.replace(at, building.string().size(), file.string());
    }
    throw StorageError(message);
  }
  catch (...)
  {
    std::filesystem::remove(building, ec);
    std::filesystem::remove(building.string() + "-journal", ec);
    throw;
  }
  detail::rename_into_place(building, file);
  Project project = open(file, OpenMode::read_write);
  (void)project.ensure_project_id();
  return project;
}

Project Project::open(const std::filesystem::path& file, OpenMode mode)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
  {
    throw StorageError(fmt::format("{}: no such project file (expected an existing *.gpkg made by 'tnav new')",
      file.string()));
  }
  const bool ro = mode == OpenMode::read_only;
  const std::filesystem::path journal = file.string() + "-journal";
  if (ro && std::filesystem::file_size(journal, ec) > 0 && !ec)
  {
    // A crash left a journal: a read-only connection cannot roll it back (SQLITE_READONLY_ROLLBACK),
    // so a read-write one does it first, when the file may be written. Its first read rolls back.
    try
    {
      const Impl recover(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, false);
      (void)recover.db.query_int("SELECT count(*) FROM sqlite_master");
    }
    catch (const StorageError&)
    {
      // Not writable: the read-only open below reports it.
    }
  }
  // One thread at a time uses a Project (see its contract), so SQLite's per-call mutex is not needed.
  auto impl = std::make_unique<Impl>(file, (ro ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE) | SQLITE_OPEN_NOMUTEX, ro);
  Connection& db = impl->db;
  const std::string name = file.string();
  // The first read is where a file that is not SQLite shows.
  const auto application_id = db.query_int("PRAGMA application_id");
  if (application_id.value_or(0) != kGpkgApplicationId)
  {
    throw StorageError(fmt::format("{}: not a tnav project (application_id is 0x{:08X}, expected 0x47504B47, a "
                                   "GeoPackage made by 'tnav new')",
      name, static_cast<std::uint32_t>(application_id.value_or(0))));
  }
  const auto user_version = db.query_int("PRAGMA user_version").value_or(0);
  if (user_version < 10200 || user_version >= 10400)
  {
    throw StorageError(fmt::format(
      "{}: GeoPackage version {} is not supported (expected 1.2 or 1.3, user_version 102xx or 103xx)", name,
      user_version));
  }
  const bool has_meta = db.query_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'app_meta'")
                          .value_or(0) == 1;
  const auto version_text =
    has_meta ? db.query_text("SELECT value FROM app_meta WHERE key = 'schema_version'") : std::nullopt;
  const auto application = has_meta ? db.query_text("SELECT value FROM app_meta WHERE key = 'application'") : std::nullopt;
  int version = 0;
  if (version_text)
  {
    const auto [p, e] = std::from_chars(version_text->data(), version_text->data() + version_text->size(), version);
    if (e != std::errc{} || p != version_text->data() + version_text->size())
    {
      version = 0;
    }
  }
  if (!has_meta || application != "tnav" || version < 1)
  {
    throw StorageError(fmt::format("{}: a GeoPackage, but not a tnav project (expected an app_meta table with "
                                   "application 'tnav' and a schema_version, as 'tnav new' writes)",
      name));
  }
  if (version > kSchemaVersion)
  {
    throw StorageError(fmt::format("{}: made by a newer tnav (project schema {}, this tnav reads up to {}; "
                                   "expected a file from this or an older version)",
      name, version, kSchemaVersion));
  }
  const auto quick = db.query_text("PRAGMA quick_check");
  if (quick != "ok")
  {
    std::string found = quick.value_or("?");
    std::replace(found.begin(), found.end(), '\n', ' '); // one line, as every message
    throw StorageError(fmt::format("{}: the file is damaged (PRAGMA quick_check: {}; expected 'ok')", name, found));
  }
  detail::guard_schema(db, name);
  if (!ro)
  {
    if (sqlite3_db_readonly(db.handle(), "main") == 1)
    {
      throw StorageError(fmt::format("{}: the file is read-only (expected a writable project file; check its "
                                     "permissions)",
        name));
    }
    impl->set_write_pragmas();
    if (version < kSchemaVersion)
    {
      // A copy of the old file first, so a failed migration loses nothing; removed on success.
      const std::filesystem::path backup = file.string() + fmt::format(".schema{}.bak", version);
      std::filesystem::remove(backup, ec);
      db.prepare("VACUUM INTO ?").bind(1, backup.string()).run();
      // The migration adds tnav's own R-tree indexes (schema 6), whose triggers this SQLite runs
      // only with trusted_schema on; the guard above found nothing foreign in the file.
      db.exec("PRAGMA trusted_schema = ON", "allowing the R-tree triggers a migration adds");
      Transaction tx(db);
      const int now = std::stoi(db.query_text("SELECT value FROM app_meta WHERE key = 'schema_version'").value_or("0"));
      if (now < kSchemaVersion)
      {
        detail::migrate(db, now);
        impl->schema = kSchemaVersion;
        // Derived data is recomputed, so the columns a migration adds are filled (schema 5 adds
        // indexes only).
        if (now < 6)
        {
          // Schema 6's derived layers (stations, named targets, tracks) from every session's shots;
          // before schema 4, the figures too.
          std::vector<std::int64_t> sessions;
          {
            Statement ids = db.prepare("SELECT id FROM sessions ORDER BY id");
            while (ids.step())
            {
              sessions.push_back(ids.column_int(0));
            }
          }
          for (const std::int64_t id : sessions)
          {
            impl->find_stations(id);
            if (now < 4)
            {
              impl->recompute(id);
            }
            else
            {
              impl->refresh_named(id, std::nullopt);
            }
          }
        }
      }
      tx.commit();
      std::filesystem::remove(backup, ec);
      version = kSchemaVersion;
    }
  }
  impl->schema = version;
  return Project(std::move(impl));
}

const std::map<std::int64_t, SessionCounts>& Project::Impl::session_counts() const
{
  const std::int64_t version = db.query_int("PRAGMA data_version").value_or(0);
  if (!counts || counts->data_version != version)
  {
    Counts fresh{version, {}};
    const std::pair<std::string_view, std::int64_t SessionCounts::*> tables[] = {
      {"observations", &SessionCounts::observations},
      {shot_table(), &SessionCounts::targets},
      {"reference_points", &SessionCounts::references},
    };
    for (const auto& [table, member] : tables)
    {
      // Each through its session_id index, in one pass.
      Statement s = db.prepare(fmt::format("SELECT session_id, count(*) FROM {} GROUP BY session_id", table));
      while (s.step())
      {
        fresh.sessions[s.column_int(0)].*member = s.column_int(1);
      }
    }
    counts = std::move(fresh);
  }
  return counts->sessions;
}

void Project::Impl::counted(std::int64_t session, const SessionCounts& delta)
{
  if (counts)
  {
    SessionCounts& c = counts->sessions[session];
    c.observations += delta.observations;
    c.targets += delta.targets;
    c.references += delta.references;
  }
}

std::vector<SessionInfo> Project::sessions() const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  Statement s = db.prepare(
    "SELECT s.id, s.name, s.created, s.origin_lat, s.origin_lon, s.origin_h, "
    "(SELECT method FROM calibrations c WHERE c.session_id = s.id AND c.active ORDER BY c.id DESC LIMIT 1), "
    "(SELECT id FROM calibrations c WHERE c.session_id = s.id AND c.active ORDER BY c.id DESC LIMIT 1) "
    "FROM sessions s ORDER BY s.id");
  std::vector<SessionInfo> out;
  while (s.step())
  {
    SessionInfo i;
    i.id = s.column_int(0);
    i.name = s.column_text(1);
    i.created = s.column_text(2);
    i.origin = {s.column_double(3), s.column_double(4), s.column_double(5)};
    if (!s.is_null(6))
    {
      i.calibration = s.column_text(6);
    }
    i.sensor_model = impl_->session_model(i.id);
    if (!s.is_null(7))
    {
      i.calibrated_model = impl_->calibration_model(s.column_int(7));
    }
    out.push_back(std::move(i));
  }
  // The counts, kept by this Project between calls (Impl::counts), after the read above.
  const std::map<std::int64_t, SessionCounts>& counts = impl_->session_counts();
  for (SessionInfo& i : out)
  {
    if (const auto it = counts.find(i.id); it != counts.end())
    {
      i.observations = it->second.observations;
      i.targets = it->second.targets;
      i.references = it->second.references;
    }
  }
  tx.commit();
  return out;
}

SessionInfo Project::session(const std::string& name) const
{
  const std::int64_t id = impl_->session_id(name);
  for (SessionInfo& s : sessions())
  {
    if (s.id == id)
    {
      return s;
    }
  }
  throw StorageError(fmt::format("{}: session '{}' vanished while it was read", impl_->where(), name));
}

std::vector<TargetRow> Project::targets(const std::optional<std::string>& session, bool raw, bool with_deleted) const
{
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  const std::optional<std::int64_t> id = session ? std::optional(impl_->session_id(*session)) : std::nullopt;
  std::vector<TargetRow> out = impl_->target_rows(id ? "WHERE t.session_id = ?" : "", id, raw);
  tx.commit();
  if (!with_deleted)
  {
    std::erase_if(out, [](const TargetRow& t) { return t.deleted; });
  }
  return out;
}

std::optional<TargetRow> Project::target(std::int64_t observation_id) const
{
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  std::vector<TargetRow> out = impl_->target_rows("WHERE t.observation_id = ?", observation_id, false);
  tx.commit();
  return out.empty() ? std::nullopt : std::optional(std::move(out.front()));
}

std::vector<Sighting> Project::observations(const std::string& session, bool with_deleted) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  Statement s = db.prepare(fmt::format("SELECT kind, name, line, {} FROM observations WHERE session_id = ? {} ORDER BY id",
    kObservationColumns, with_deleted ? std::string() : "AND NOT " + impl_->deleted_sql("observations.id")));
  s.bind(1, id);
  std::vector<Sighting> out;
  while (s.step())
  {
    Sighting sg;
    sg.kind = s.column_text(0) == "reference" ? SightingKind::reference : SightingKind::target;
    sg.name = s.column_text(1);
    sg.line = static_cast<std::size_t>(s.column_optional_int(2).value_or(0));
    sg.observation = read_observation(s, 3);
    out.push_back(std::move(sg));
  }
  tx.commit();
  return out;
}

std::vector<std::int64_t> Project::observation_stations(const std::string& session, bool with_deleted) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  const std::string deleted = with_deleted ? std::string() : "AND NOT " + impl_->deleted_sql("observations.id");
  std::vector<std::int64_t> out;
  if (impl_->schema < 6)
  {
    Statement n = db.prepare(fmt::format("SELECT count(*) FROM observations WHERE session_id = ? {}", deleted));
    n.bind(1, id);
    out.assign(n.step() ? static_cast<std::size_t>(n.column_int(0)) : 0, 0);
    tx.commit();
    return out;
  }
  struct Station
  {
    std::int64_t number = 0;
    Vector3 ecef = Vector3::Zero();
    double first = 0;
    double last = 0;
    std::string label;
  };
  std::vector<Station> stations;
  {
    Statement st = db.prepare(fmt::format("SELECT station, lat, lon, h, first_seconds, last_seconds, {} FROM stations "
                                          "WHERE session_id = ? ORDER BY station",
      impl_->schema >= 7 ? "label" : "NULL"));
    st.bind(1, id);
    while (st.step())
    {
      stations.push_back({st.column_int(0), to_ecef({st.column_double(1), st.column_double(2), st.column_double(3)}),
        st.column_optional_double(4).value_or(0), st.column_optional_double(5).value_or(0),
        st.column_optional_text(6).value_or("")});
    }
  }
  Statement s = db.prepare(fmt::format("SELECT kind, (SELECT station FROM shots WHERE observation_id = observations.id), "
                                       "{}, time, lat, lon, h FROM observations WHERE session_id = ? {} ORDER BY id",
    impl_->schema >= 7 ? "station" : "NULL", deleted));
  s.bind(1, id);
  while (s.step())
  {
    if (s.column_text(0) != "reference")
    {
      out.push_back(s.column_optional_int(1).value_or(0));
      continue;
    }
    const std::string label = s.column_optional_text(2).value_or("");
    const double time = s.column_double(3);
    const Vector3 ecef = to_ecef({s.column_double(4), s.column_double(5), s.column_double(6)});
    std::int64_t found = 0;
    double nearest = kStationRadius;
    for (const Station& st : stations)
    {
      if (!label.empty())
      {
        if (st.label == label)
        {
          found = st.number;
          break;
        }
        continue;
      }
      const double d = (ecef - st.ecef).norm();
      if (time >= st.first && time <= st.last && d <= nearest)
      {
        nearest = d;
        found = st.number;
      }
    }
    out.push_back(found);
  }
  tx.commit();
  return out;
}

std::vector<StoredReference> Project::references(const std::optional<std::string>& session) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::optional<std::int64_t> id = session ? std::optional(impl_->session_id(*session)) : std::nullopt;
  Statement s = db.prepare(fmt::format("SELECT session, name, lat, lon, h, sigma_m FROM reference_points {} ORDER BY fid",
    id ? "WHERE session_id = ?" : ""));
  if (id)
  {
    s.bind(1, *id);
  }
  std::vector<StoredReference> out;
  while (s.step())
  {
    StoredReference r;
    r.session = s.column_text(0);
    r.point.name = s.column_text(1);
    r.point.position = {s.column_double(2), s.column_double(3), s.column_double(4)};
    r.point.sigma = s.column_double(5);
    out.push_back(std::move(r));
  }
  tx.commit();
  return out;
}

std::int64_t Project::store_calibration(const std::string& session, const std::string& method,
  const Calibration& calibration, double residual_rms_m, const std::string& report_json,
  const std::optional<SensorModel>& calibrated_model)
{
  Impl& p = *impl_;
  p.check_writable();
  if (!(std::isfinite(calibration.heading_bias) && std::isfinite(calibration.pitch_bias) &&
        std::isfinite(calibration.range_scale) && calibration.range_scale > 0 &&
        calibration.observer_offset_enu.allFinite()))
  {
    throw Error(fmt::format("{}: the calibration of session '{}' has a non-finite value or a range scale <= 0 "
                            "(expected finite biases and offsets and a range scale > 0)",
      p.where(), session));
  }
  Connection& db = p.db;
  Transaction tx(db);
  const std::int64_t id = p.session_id(session);
  db.prepare("UPDATE calibrations SET active = 0 WHERE session_id = ?").bind(1, id).run();
  db.prepare("INSERT INTO calibrations (session_id, method, heading_bias_deg, pitch_bias_deg, range_scale, offset_e_m, "
             "offset_n_m, offset_u_m, residual_rms_m, report_json, active) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 1)")
    .bind(1, id)
    .bind(2, method)
    .bind(3, calibration.heading_bias)
    .bind(4, calibration.pitch_bias)
    .bind(5, calibration.range_scale)
    .bind(6, calibration.observer_offset_enu.x())
    .bind(7, calibration.observer_offset_enu.y())
    .bind(8, calibration.observer_offset_enu.z())
    .bind(9, residual_rms_m)
    .bind(10, report_json)
    .run();
  const std::int64_t cal_id = db.last_insert_rowid();
  if (calibrated_model)
  {
    std::string set;
    for (const std::string_view column : detail::kSensorColumns)
    {
      set += fmt::format("{}{} = ?", set.empty() ? "" : ", ", column);
    }
    Statement update = db.prepare(fmt::format("UPDATE calibrations SET {} WHERE id = ?", set));
    const auto values = detail::sensor_values(*calibrated_model);
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      update.bind(static_cast<int>(i) + 1, values[i]);
    }
    update.bind(static_cast<int>(values.size()) + 1, cal_id);
    update.run();
  }
  detail::touch_contents(db, "calibrations");
  p.recompute(id);
  tx.commit();
  return cal_id;
}

void Project::remove_calibration(const std::string& session)
{
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  const std::int64_t id = p.session_id(session);
  p.db.prepare("UPDATE calibrations SET active = 0 WHERE session_id = ?").bind(1, id).run();
  detail::touch_contents(p.db, "calibrations");
  p.recompute(id);
  tx.commit();
}

std::vector<StoredCalibration> Project::calibrations(const std::string& session) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  Statement s = db.prepare("SELECT id, method, created, heading_bias_deg, pitch_bias_deg, range_scale, offset_e_m, "
                           "offset_n_m, offset_u_m, residual_rms_m, report_json, active FROM calibrations "
                           "WHERE session_id = ? ORDER BY id");
  s.bind(1, id);
  std::vector<StoredCalibration> out;
  while (s.step())
  {
    StoredCalibration c;
    c.id = s.column_int(0);
    c.session = session;
    c.method = s.column_text(1);
    c.created = s.column_text(2);
    c.calibration = read_calibration(s, 3);
    impl_->read_calibration_report(c.id, c.calibration);
    c.residual_rms_m = s.column_optional_double(9).value_or(0);
    c.report_json = s.column_text(10);
    c.active = s.column_int(11) != 0;
    out.push_back(std::move(c));
  }
  tx.commit();
  return out;
}

std::optional<StoredCalibration> Project::active_calibration(const std::string& session) const
{
  std::optional<StoredCalibration> found;
  for (StoredCalibration& c : calibrations(session))
  {
    if (c.active)
    {
      found = std::move(c);
    }
  }
  return found;
}

std::int64_t Project::recompute_targets(const std::string& session)
{
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  const std::int64_t n = p.recompute(p.session_id(session));
  tx.commit();
  return n;
}

IntegrityReport Project::check_integrity() const
{
  IntegrityReport report;
  Connection& db = impl_->db;
  Statement integrity = db.prepare("PRAGMA integrity_check");
  while (integrity.step())
  {
    const std::string line = integrity.column_text(0);
    if (line != "ok")
    {
      report.problems.push_back(line);
    }
  }
  Statement fk = db.prepare("PRAGMA foreign_key_check");
  while (fk.step())
  {
    report.problems.push_back(fmt::format("foreign key: table {} row {} refers to a missing row of {}",
      fk.column_text(0), fk.column_int(1), fk.column_text(2)));
  }
  report.ok = report.problems.empty();
  return report;
}

std::optional<std::int64_t> Project::last_observation_id(const std::string& session) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  Statement s = db.prepare("SELECT max(id) FROM observations WHERE session_id = ?");
  s.bind(1, id);
  std::optional<std::int64_t> out;
  if (s.step())
  {
    out = s.column_optional_int(0);
  }
  tx.commit();
  return out;
}

bool Project::remove_observation(std::int64_t observation_id)
{
  Impl& p = *impl_;
  p.check_writable();
  Connection& db = p.db;
  Transaction tx(db);
  Statement find = db.prepare("SELECT session_id FROM observations WHERE id = ?");
  find.bind(1, observation_id);
  if (!find.step())
  {
    return false;
  }
  const std::int64_t session = find.column_int(0);
  std::optional<std::string> name;
  {
    Statement named = db.prepare("SELECT name FROM shots WHERE observation_id = ?");
    named.bind(1, observation_id);
    if (named.step())
    {
      name = named.column_text(0);
    }
  }
  db.prepare("DELETE FROM shots WHERE observation_id = ?").bind(1, observation_id).run();
  const std::int64_t targets = sqlite3_changes64(db.handle());
  // Its deletions and restores go with it (undo removes the observation itself).
  db.prepare("DELETE FROM deletions WHERE observation_id = ?").bind(1, observation_id).run();
  db.prepare("DELETE FROM observer_positions WHERE observation_id = ?").bind(1, observation_id).run();
  db.prepare("DELETE FROM observations WHERE id = ?").bind(1, observation_id).run();
  if (name)
  {
    p.refresh_named(session, std::vector<std::string>{*name});
  }
  for (const std::string_view table : {"shots", "observer_positions", "targets", "tracks"})
  {
    detail::touch_contents(db, table);
  }
  detail::touch_contents(db, "observations");
  detail::touch_contents(db, "deletions");
  tx.commit();
  p.counted(session, {-1, -targets, 0});
  return true;
}

std::int64_t Project::rename_target(const std::string& session, const std::string& from, const std::string& to)
{
  Impl& p = *impl_;
  p.check_writable();
  if (to.empty())
  {
    throw UsageError("the new target name is empty (expected a name)");
  }
  Connection& db = p.db;
  Transaction tx(db);
  const std::int64_t id = p.session_id(session);
  Statement ref = db.prepare("SELECT 1 FROM reference_points WHERE session_id = ? AND name = ?");
  ref.bind(1, id).bind(2, to);
  if (ref.step())
  {
    throw UsageError(fmt::format("'{}' is the name of a reference point of session '{}' (expected a target name "
                                 "that no reference point uses)",
      to, session));
  }
  if (from != to)
  {
    Statement taken = db.prepare("SELECT 1 FROM shots WHERE session_id = ? AND name = ?");
    taken.bind(1, id).bind(2, to);
    if (taken.step())
    {
      throw UsageError(fmt::format("session '{}' already has a target named '{}' (expected a new name)", session, to));
    }
  }
  Statement count = db.prepare("SELECT count(*) FROM shots WHERE session_id = ? AND name = ?");
  count.bind(1, id).bind(2, from);
  count.step();
  const std::int64_t n = count.column_int(0);
  if (n == 0 || from == to)
  {
    return n;
  }
  db.prepare("UPDATE observer_positions SET sighted = ? WHERE session_id = ? AND observation_id IN "
             "(SELECT observation_id FROM shots WHERE session_id = ? AND name = ?)")
    .bind(1, to)
    .bind(2, id)
    .bind(3, id)
    .bind(4, from)
    .run();
  db.prepare("UPDATE shots SET name = ? WHERE session_id = ? AND name = ?").bind(1, to).bind(2, id).bind(3, from).run();
  p.refresh_named(id, std::vector<std::string>{from, to});
  detail::touch_contents(db, "shots");
  detail::touch_contents(db, "targets");
  detail::touch_contents(db, "tracks");
  detail::touch_contents(db, "observer_positions");
  tx.commit();
  return n;
}

} // namespace tnav::storage
