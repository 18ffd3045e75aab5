// A session whole, copied between projects (Project::record, write_record, extend_record,
// copy_to), and the merge of several project files (plan_merge, apply_merge).

#include "project_impl.hpp"

#include <tnav/core/geodesy.hpp>
#include <tnav/core/validate.hpp>
#include <tnav/storage/geometry.hpp>
#include <tnav/storage/merge.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace tnav::storage
{

using detail::Connection;
using detail::kObservationColumns;
using detail::read_calibration;
using detail::read_observation;
using detail::read_reported;
using detail::Statement;
using detail::Transaction;

namespace
{

// The key of a calibration among a session's: its method and the time it was stored.
using CalibrationKey = std::pair<std::string, std::string>;
// The key of a deletions log entry: its observation (index), action, time and note.
using DeletionKey = std::tuple<std::size_t, bool, std::string, std::string>;

CalibrationKey key_of(const SessionRecord::StoredCal& c)
{
  return {c.method, c.created};
}

DeletionKey key_of(const SessionRecord::Deletion& d)
{
  return {d.entry, d.deleted, d.time, d.note.value_or("")};
}

// What `add` has that `have` has not: its calibrations and deletions, by index.
struct Missing
{
  std::vector<std::size_t> calibrations;
  std::vector<std::size_t> deletions;
};

Missing missing(const SessionRecord& have, const SessionRecord& add)
{
  std::set<CalibrationKey> cals;
  for (const auto& c : have.calibrations)
  {
    cals.insert(key_of(c));
  }
  std::set<DeletionKey> dels;
  for (const auto& d : have.deletions)
  {
    dels.insert(key_of(d));
  }
  Missing out;
  for (std::size_t i = 0; i < add.calibrations.size(); ++i)
  {
    if (!cals.contains(key_of(add.calibrations[i])))
    {
      out.calibrations.push_back(i);
    }
  }
  for (std::size_t i = 0; i < add.deletions.size(); ++i)
  {
    if (!dels.contains(key_of(add.deletions[i])))
    {
      out.deletions.push_back(i);
    }
  }
  return out;
}

void insert_calibration(Connection& db, std::int64_t session, const SessionRecord::StoredCal& c)
{
  Statement s = db.prepare(fmt::format(
    "INSERT INTO calibrations (session_id, method, created, heading_bias_deg, pitch_bias_deg, range_scale, "
    "offset_e_m, offset_n_m, offset_u_m, residual_rms_m, report_json, active, {}) VALUES (?{})",
    detail::sensor_column_list(), [] {
      std::string q;
      for (int i = 1; i < 26; ++i)
      {
        q += ", ?";
      }
      return q;
    }()));
  s.bind(1, session).bind(2, c.method).bind(3, c.created);
  s.bind(4, c.calibration.heading_bias).bind(5, c.calibration.pitch_bias).bind(6, c.calibration.range_scale);
  s.bind(7, c.calibration.observer_offset_enu.x()).bind(8, c.calibration.observer_offset_enu.y());
  s.bind(9, c.calibration.observer_offset_enu.z());
  s.bind(10, c.residual_rms_m).bind(11, c.report_json).bind(12, c.active ? 1 : 0);
  if (c.calibrated_model)
  {
    const auto values = detail::sensor_values(*c.calibrated_model);
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      s.bind(13 + static_cast<int>(i), values[i]);
    }
  }
  else
  {
    for (int i = 0; i < 14; ++i)
    {
      s.bind_null(13 + i);
    }
  }
  s.run();
}

void insert_deletion(Connection& db, std::int64_t session, std::int64_t observation, const SessionRecord::Deletion& d)
{
  db.prepare("INSERT INTO deletions (observation_id, session_id, action, time, note) VALUES (?, ?, ?, ?, ?)")
    .bind(1, observation)
    .bind(2, session)
    .bind(3, d.deleted ? "delete" : "restore")
    .bind(4, d.time)
    .bind(5, d.note)
    .run();
}

std::vector<std::int64_t> observation_ids(const Connection& db, std::int64_t session)
{
  Statement s = db.prepare("SELECT id FROM observations WHERE session_id = ? ORDER BY id");
  s.bind(1, session);
  std::vector<std::int64_t> ids;
  while (s.step())
  {
    ids.push_back(s.column_int(0));
  }
  return ids;
}

// Marks as active the calibration of `session` that is `record`'s active one (none: no active one).
void set_active(Connection& db, std::int64_t session, const SessionRecord& record)
{
  db.prepare("UPDATE calibrations SET active = 0 WHERE session_id = ?").bind(1, session).run();
  for (const auto& c : record.calibrations)
  {
    if (c.active)
    {
      db.prepare("UPDATE calibrations SET active = 1 WHERE id = (SELECT max(id) FROM calibrations WHERE session_id = ? "
                 "AND method = ? AND created = ?)")
        .bind(1, session)
        .bind(2, c.method)
        .bind(3, c.created)
        .run();
    }
  }
}

} // namespace

std::uint64_t fingerprint(const SessionRecord& record)
{
  std::uint64_t h = 0xcbf29ce484222325ULL; // FNV-1a, 64 bits
  const auto bytes = [&h](const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i)
    {
      h = (h ^ p[i]) * 0x100000001b3ULL;
    }
  };
  const auto text = [&](std::string_view s) {
    const std::uint64_t n = s.size();
    bytes(&n, sizeof n);
    bytes(s.data(), s.size());
  };
  const auto number = [&](double v) {
    // 0 and -0 alike, every NaN alike.
    const std::uint64_t b = std::isnan(v) ? 0x7ff8000000000000ULL : std::bit_cast<std::uint64_t>(v == 0 ? 0.0 : v);
    bytes(&b, sizeof b);
  };
  for (const SessionRecord::Entry& e : record.entries)
  {
    const Sighting& s = e.sighting;
    const Observation& o = s.observation;
    text(to_string(s.kind));
    text(s.name);
    for (const double v : {o.time, o.observer.lat, o.observer.lon, o.observer.h, o.attitude.heading, o.attitude.pitch,
           o.attitude.roll, o.range})
    {
      number(v);
    }
    text(s.motion ? to_string(*s.motion) : std::string_view("-"));
    text(s.station);
    for (const double v : {e.reported.east, e.reported.north, e.reported.up, e.reported.heading, e.reported.pitch})
    {
      number(v);
    }
  }
  return h;
}

SessionRecord Project::record(const std::string& session) const
{
  const Impl& p = *impl_;
  const Connection& db = p.db;
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  const std::int64_t id = p.session_id(session);
  SessionRecord r;
  r.name = session;
  {
    Statement s = db.prepare("SELECT created FROM sessions WHERE id = ?");
    s.bind(1, id);
    s.step();
    r.created = s.column_text(0);
  }
  r.origin = p.session_origin(id);
  r.sensor_model = p.session_model(id);
  std::string reported;
  if (p.schema >= 4)
  {
    for (const std::string_view column : detail::kReportedSigmaColumns)
    {
      reported += fmt::format(", o.{}", column);
    }
  }
  else
  {
    reported = ", NULL, NULL, NULL, NULL, NULL";
  }
  Statement obs = db.prepare(fmt::format(
    "SELECT o.id, o.kind, o.name, o.line, o.source, {}{}, {}, {}, t.name FROM observations o "
    "LEFT JOIN {} t ON t.observation_id = o.id WHERE o.session_id = ? ORDER BY o.id",
    [] {
      std::string c;
      for (const char* name : {"time", "lat", "lon", "h", "heading", "pitch", "roll", "range"})
      {
        c += fmt::format("{}o.{}", c.empty() ? "" : ", ", name);
      }
      return c;
    }(),
    reported, p.schema >= 6 ? "o.motion" : "NULL", p.schema >= 7 ? "o.station" : "NULL", p.shot_table()));
  obs.bind(1, id);
  std::map<std::int64_t, std::size_t> index;
  while (obs.step())
  {
    SessionRecord::Entry e;
    index.emplace(obs.column_int(0), r.entries.size());
    e.sighting.kind = obs.column_text(1) == "reference" ? SightingKind::reference : SightingKind::target;
    e.sighting.name = obs.column_text(2);
    e.sighting.line = static_cast<std::size_t>(obs.column_optional_int(3).value_or(0));
    e.source = obs.column_optional_text(4).value_or("");
    e.sighting.observation = read_observation(obs, 5);
    e.reported = read_reported(obs, 13);
    if (const auto motion = obs.column_optional_text(18))
    {
      e.sighting.motion = parse_motion(*motion);
    }
    e.sighting.station = obs.column_optional_text(19).value_or("");
    e.shot_name = obs.column_optional_text(20).value_or(e.sighting.name);
    r.entries.push_back(std::move(e));
  }
  {
    Statement s = db.prepare("SELECT name, lat, lon, h, sigma_m FROM reference_points WHERE session_id = ? ORDER BY fid");
    s.bind(1, id);
    while (s.step())
    {
      r.references.push_back({s.column_text(0), {s.column_double(1), s.column_double(2), s.column_double(3)},
        s.column_double(4)});
    }
  }
  {
    Statement s = db.prepare("SELECT id, method, created, heading_bias_deg, pitch_bias_deg, range_scale, offset_e_m, "
                             "offset_n_m, offset_u_m, residual_rms_m, report_json, active FROM calibrations "
                             "WHERE session_id = ? ORDER BY id");
    s.bind(1, id);
    while (s.step())
    {
      SessionRecord::StoredCal c;
      const std::int64_t cal = s.column_int(0);
      c.method = s.column_text(1);
      c.created = s.column_text(2);
      c.calibration = read_calibration(s, 3);
      p.read_calibration_report(cal, c.calibration);
      c.residual_rms_m = s.column_optional_double(9);
      c.report_json = s.column_text(10);
      c.active = s.column_int(11) != 0;
      c.calibrated_model = p.calibration_model(cal);
      r.calibrations.push_back(std::move(c));
    }
  }
  if (p.schema >= 7)
  {
    Statement s = db.prepare("SELECT observation_id, action, time, note FROM deletions WHERE session_id = ? ORDER BY id");
    s.bind(1, id);
    while (s.step())
    {
      const auto at = index.find(s.column_int(0));
      if (at == index.end())
      {
        continue; // an entry of an observation an undo removed
      }
      r.deletions.push_back({at->second, s.column_text(1) == "delete", s.column_text(2), s.column_optional_text(3)});
    }
  }
  tx.commit();
  return r;
}

void Project::write_record(const SessionRecord& record, const std::string& as)
{
  Impl& p = *impl_;
  p.check_writable();
  if (p.db.prepare("SELECT 1 FROM sessions WHERE name = ?").bind(1, as).step())
  {
    throw StorageError(fmt::format("{}: session '{}' exists already (expected a new session name)", p.where(), as));
  }
  // The observations through import, a run of one source at a time (an import keeps one source).
  std::size_t first = 0;
  bool references_written = false;
  while (first < record.entries.size() || !references_written)
  {
    std::size_t end = first;
    while (end < record.entries.size() && record.entries[end].source == record.entries[first].source)
    {
      ++end;
    }
    std::vector<Sighting> sightings;
    std::vector<ShotSigma> reported;
    for (std::size_t i = first; i < end; ++i)
    {
      sightings.push_back(record.entries[i].sighting);
      reported.push_back(record.entries[i].reported);
    }
    const std::span<const ReferencePoint> references =
      references_written ? std::span<const ReferencePoint>{} : std::span<const ReferencePoint>(record.references);
    if (sightings.empty() && references.empty())
    {
      // A session with nothing in it yet: its row alone.
      Statement insert = p.db.prepare(fmt::format("INSERT INTO sessions (name, origin_lat, origin_lon, origin_h, {}) "
                                                  "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        detail::sensor_column_list()));
      insert.bind(1, as).bind(2, record.origin.lat).bind(3, record.origin.lon).bind(4, record.origin.h);
      const auto values = detail::sensor_values(record.sensor_model);
      for (std::size_t i = 0; i < values.size(); ++i)
      {
        insert.bind(5 + static_cast<int>(i), values[i]);
      }
      insert.run();
      detail::touch_contents(p.db, "sessions");
    }
    else
    {
      ImportOptions options;
      options.session = as;
      options.allow_duplicates = true;
      options.source = first < end ? record.entries[first].source : std::string();
      options.references_source = record.name;
      options.sensor_model = record.sensor_model;
      // The figures come with the recompute below.
      options.uncertainty = false;
      options.reported = reported;
      (void)import(sightings, references, options);
    }
    references_written = true;
    first = end;
  }
  Connection& db = p.db;
  Transaction tx(db);
  const std::int64_t id = p.session_id(as);
  db.prepare("UPDATE sessions SET created = ?, origin_lat = ?, origin_lon = ?, origin_h = ? WHERE id = ?")
    .bind(1, record.created)
    .bind(2, record.origin.lat)
    .bind(3, record.origin.lon)
    .bind(4, record.origin.h)
    .bind(5, id)
    .run();
  for (const auto& c : record.calibrations)
  {
    insert_calibration(db, id, c);
  }
  const std::vector<std::int64_t> ids = observation_ids(db, id);
  for (const auto& d : record.deletions)
  {
    insert_deletion(db, id, ids.at(d.entry), d);
  }
  for (std::size_t i = 0; i < record.entries.size(); ++i)
  {
    const SessionRecord::Entry& e = record.entries[i];
    if (e.sighting.kind == SightingKind::target && e.shot_name != e.sighting.name)
    {
      db.prepare("UPDATE shots SET name = ? WHERE observation_id = ?").bind(1, e.shot_name).bind(2, ids[i]).run();
      db.prepare("UPDATE observer_positions SET sighted = ? WHERE observation_id = ?")
        .bind(1, e.shot_name)
        .bind(2, ids[i])
        .run();
    }
  }
  for (const std::string_view table : {"sessions", "calibrations", "deletions", "observer_positions"})
  {
    detail::touch_contents(db, table);
  }
  p.recompute(id);
  tx.commit();
}

std::pair<std::size_t, std::size_t> Project::extend_record(const SessionRecord& record, const std::string& as)
{
  Impl& p = *impl_;
  p.check_writable();
  const SessionRecord have = this->record(as);
  if (have.entries.size() != record.entries.size() || fingerprint(have) != fingerprint(record))
  {
    throw StorageError(fmt::format("{}: session '{}' does not hold the observations of session '{}' (expected the "
                                   "same observations to add its calibrations and deletions)",
      p.where(), as, record.name));
  }
  const Missing add = missing(have, record);
  if (add.calibrations.empty() && add.deletions.empty())
  {
    return {0, 0};
  }
  Connection& db = p.db;
  Transaction tx(db);
  const std::int64_t id = p.session_id(as);
  for (const std::size_t i : add.calibrations)
  {
    SessionRecord::StoredCal c = record.calibrations[i];
    c.active = false;
    insert_calibration(db, id, c);
  }
  if (!add.calibrations.empty())
  {
    set_active(db, id, record);
  }
  const std::vector<std::int64_t> ids = observation_ids(db, id);
  for (const std::size_t i : add.deletions)
  {
    insert_deletion(db, id, ids.at(record.deletions[i].entry), record.deletions[i]);
  }
  detail::touch_contents(db, "calibrations");
  detail::touch_contents(db, "deletions");
  p.recompute(id);
  tx.commit();
  return {add.calibrations.size(), add.deletions.size()};
}

void Project::copy_to(const std::filesystem::path& file) const
{
  impl_->db.prepare("VACUUM INTO ?").bind(1, file.string()).run();
}

bool MergePlan::changes() const
{
  if (crs)
  {
    return true;
  }
  for (const MergeAction& a : actions)
  {
    if (a.kind != MergeAction::Kind::same)
    {
      return true;
    }
  }
  return false;
}

MergeSource source_of(const Project& project, const std::filesystem::path& file)
{
  MergeSource source{file.string(), file.stem().string(), {}, project.crs()};
  for (const SessionInfo& s : project.sessions())
  {
    source.sessions.push_back(project.record(s.name));
  }
  return source;
}

MergePlan plan_merge(const Project* out, const std::filesystem::path& out_file, std::span<const MergeSource> inputs)
{
  // The sessions the merged file will hold, as the plan grows.
  struct Held
  {
    std::string name;
    std::string file;
    std::uint64_t fingerprint = 0;
    const SessionRecord* record = nullptr;
  };
  std::vector<SessionRecord> own; // the output's sessions
  std::vector<Held> held;
  if (out != nullptr)
  {
    for (const SessionInfo& s : out->sessions())
    {
      own.push_back(out->record(s.name));
    }
    for (const SessionRecord& r : own)
    {
      held.push_back({r.name, out_file.string(), fingerprint(r), &r});
    }
  }
  MergePlan plan;
  plan.actions.reserve([&] {
    std::size_t n = 0;
    for (const MergeSource& in : inputs)
    {
      n += in.sessions.size();
    }
    return n;
  }()); // held points into the actions' records: no reallocation
  // The project CRS: the output's own, else the first input's; another one is said, not refused.
  std::optional<ProjectCrs> kept = out != nullptr ? out->crs() : std::nullopt;
  std::string kept_from = out_file.string();
  for (const MergeSource& in : inputs)
  {
    if (!in.crs)
    {
      continue;
    }
    if (!kept)
    {
      kept = in.crs;
      kept_from = in.file;
      plan.crs = in.crs;
    }
    else if (in.crs->code != kept->code && (in.crs->wkt2.empty() || in.crs->wkt2 != kept->wkt2))
    {
      plan.crs_disagreements.push_back({in.file, in.crs->code, kept->code, kept_from});
    }
  }
  for (const MergeSource& in : inputs)
  {
    const std::string& file = in.file;
    for (const SessionRecord& record : in.sessions)
    {
      MergeAction a;
      a.file = file;
      a.from = record.name;
      a.record = record;
      a.observations = a.record.entries.size();
      const std::uint64_t fp = fingerprint(a.record);
      const Held* same = nullptr;
      for (const Held& h : held)
      {
        if (h.fingerprint == fp && h.record->entries.size() == a.record.entries.size())
        {
          same = &h;
          break;
        }
      }
      if (same != nullptr)
      {
        const Missing m = missing(*same->record, a.record);
        a.as = same->name;
        a.calibrations = m.calibrations.size();
        a.deletions = m.deletions.size();
        a.kind = m.calibrations.empty() && m.deletions.empty() ? MergeAction::Kind::same : MergeAction::Kind::extend;
        plan.actions.push_back(std::move(a));
        continue;
      }
      // Reference points: one name, one point, across files.
      for (const ReferencePoint& r : a.record.references)
      {
        const Vector3 here = to_ecef(r.position);
        for (const Held& h : held)
        {
          if (h.file == file)
          {
            continue;
          }
          for (const ReferencePoint& o : h.record->references)
          {
            if (o.name != r.name)
            {
              continue;
            }
            const double d = (to_ecef(o.position) - here).norm();
            if (d > kReferenceMatchTolerance)
            {
              throw Error(fmt::format("{}: reference point '{}' of session '{}' is {:.3f} m from reference point '{}' "
                                      "of session '{}' in {} (expected one name to be one point: within {} m); "
                                      "rename one of them or correct its position, then merge again",
                file, r.name, a.from, d, o.name, h.name, h.file, kReferenceMatchTolerance));
            }
            plan.matched.push_back({r.name, file, h.file, d});
          }
        }
      }
      const auto taken = [&](const std::string& name) {
        for (const Held& h : held)
        {
          if (h.name == name)
          {
            return true;
          }
        }
        return false;
      };
      std::string as = a.from;
      if (taken(as))
      {
        const std::string base = fmt::format("{}/{}", in.stem, a.from);
        as = base;
        for (int k = 2; taken(as); ++k)
        {
          as = fmt::format("{}#{}", base, k);
        }
      }
      a.as = as;
      a.kind = MergeAction::Kind::add;
      a.calibrations = a.record.calibrations.size();
      a.deletions = a.record.deletions.size();
      plan.actions.push_back(std::move(a));
      held.push_back({as, file, fp, &plan.actions.back().record});
    }
  }
  return plan;
}

void apply_merge(Project& out, const MergePlan& plan)
{
  for (const MergeAction& a : plan.actions)
  {
    switch (a.kind)
    {
    case MergeAction::Kind::add:
      out.write_record(a.record, a.as);
      break;
    case MergeAction::Kind::extend:
      (void)out.extend_record(a.record, a.as);
      break;
    case MergeAction::Kind::same:
      break;
    }
  }
  if (plan.crs)
  {
    out.set_crs(plan.crs);
  }
}

} // namespace tnav::storage

namespace tnav::storage
{

std::optional<std::string> Project::project_id() const
{
  return impl_->db.query_text("SELECT value FROM app_meta WHERE key = 'project_id'");
}

std::string Project::ensure_project_id()
{
  if (auto id = project_id())
  {
    return *id;
  }
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  // A version 4 UUID (RFC 4122: random, the version and variant bits set).
  p.db.exec("INSERT OR IGNORE INTO app_meta (key, value) SELECT 'project_id', lower(hex(b) ) FROM (SELECT "
            "randomblob(16) AS b)",
    "giving the project an id");
  std::string hex = p.db.query_text("SELECT value FROM app_meta WHERE key = 'project_id'").value_or("");
  if (hex.size() == 32)
  {
    hex[12] = '4';
    hex[16] = "89ab"[std::stoi(hex.substr(16, 1), nullptr, 16) & 3];
    const std::string uuid = fmt::format("{}-{}-{}-{}-{}", hex.substr(0, 8), hex.substr(8, 4), hex.substr(12, 4),
      hex.substr(16, 4), hex.substr(20));
    p.db.prepare("UPDATE app_meta SET value = ? WHERE key = 'project_id'").bind(1, uuid).run();
  }
  detail::touch_contents(p.db, "app_meta");
  tx.commit();
  return *project_id();
}

std::vector<Project::Column> Project::columns(std::string_view table) const
{
  std::vector<Column> cols;
  Statement info = impl_->db.prepare(fmt::format("PRAGMA table_info(\"{}\")", table));
  while (info.step())
  {
    std::string type = info.column_text(2);
    std::transform(type.begin(), type.end(), type.begin(), [](unsigned char c) { return std::toupper(c); });
    cols.push_back({info.column_text(1), type});
  }
  if (cols.empty())
  {
    throw StorageError(
      fmt::format("{}: no table '{}' (expected a project of schema {})", impl_->where(), table, kSchemaVersion));
  }
  return cols;
}

void Project::read_tables(std::span<const std::string_view> tables,
  const std::function<void(std::string_view, std::span<const Column>)>& columns,
  const std::function<void(std::span<const std::optional<std::string>>)>& row) const
{
  const Connection& db = impl_->db;
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  for (const std::string_view table : tables)
  {
    const std::vector<Column> cols = this->columns(table);
    columns(table, cols);
    std::string list;
    for (const Column& c : cols)
    {
      list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", c.name);
    }
    Statement s = db.prepare(fmt::format("SELECT {} FROM \"{}\" ORDER BY rowid", list, table));
    std::vector<std::optional<std::string>> values(cols.size());
    while (s.step())
    {
      for (std::size_t i = 0; i < cols.size(); ++i)
      {
        const int k = static_cast<int>(i);
        const int type = s.column_type(k);
        if (type == SQLITE_NULL)
        {
          values[i].reset();
        }
        else if (type == SQLITE_INTEGER)
        {
          values[i] = std::to_string(s.column_int(k));
        }
        else if (type == SQLITE_FLOAT)
        {
          values[i] = fmt::format("{}", s.column_double(k));
        }
        else if (type == SQLITE_BLOB)
        {
          int size = 0;
          const unsigned char* blob = s.column_blob(k, size);
          // The GeoPackage header: 'GP', version, flags (envelope code in bits 1-3), srs_id, envelope.
          static constexpr int kEnvelope[] = {0, 32, 48, 48, 64};
          const int code = size >= 8 ? (blob[3] >> 1) & 7 : 0;
          const int skip = 8 + (code < 5 ? kEnvelope[code] : 0);
          if (size < skip || blob[0] != 'G' || blob[1] != 'P')
          {
            values[i].reset();
            continue;
          }
          std::string hex;
          hex.reserve(static_cast<std::size_t>(size - skip) * 2);
          for (int b = skip; b < size; ++b)
          {
            hex += "0123456789abcdef"[blob[b] >> 4];
            hex += "0123456789abcdef"[blob[b] & 15];
          }
          values[i] = std::move(hex);
        }
        else
        {
          values[i] = s.column_text(k);
        }
      }
      row(values);
    }
  }
  tx.commit();
}

namespace
{

// A geometry as read_tables gives it (the hex of its ISO WKB) as a GeoPackage blob, through the
// project's own encoders; nullopt for anything but a Point Z or a LineString Z.
std::optional<std::vector<std::uint8_t>> geometry_blob(std::string_view hex)
{
  if (hex.size() % 2 != 0)
  {
    return std::nullopt;
  }
  std::vector<std::uint8_t> wkb(hex.size() / 2);
  for (std::size_t i = 0; i < wkb.size(); ++i)
  {
    const auto digit = [](char c) -> int {
      return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    };
    const int high = digit(hex[2 * i]);
    const int low = digit(hex[2 * i + 1]);
    if (high < 0 || low < 0)
    {
      return std::nullopt;
    }
    wkb[i] = static_cast<std::uint8_t>(high * 16 + low);
  }
  std::size_t at = 1;
  if (wkb.size() < 5 || wkb[0] > 1)
  {
    return std::nullopt;
  }
  const bool little = wkb[0] == 1;
  const auto read_u32 = [&](std::uint32_t& v) {
    if (at + 4 > wkb.size())
    {
      return false;
    }
    v = 0;
    for (int b = 0; b < 4; ++b)
    {
      v |= static_cast<std::uint32_t>(wkb[at + static_cast<std::size_t>(little ? b : 3 - b)]) << (8 * b);
    }
    at += 4;
    return true;
  };
  const auto read_point = [&](Geodetic& g) {
    std::array<double, 3> xyz{};
    for (double& c : xyz)
    {
      if (at + 8 > wkb.size())
      {
        return false;
      }
      std::uint64_t v = 0;
      for (int b = 0; b < 8; ++b)
      {
        v |= static_cast<std::uint64_t>(wkb[at + static_cast<std::size_t>(little ? b : 7 - b)]) << (8 * b);
      }
      c = std::bit_cast<double>(v);
      at += 8;
    }
    g = {xyz[1], xyz[0], xyz[2]};
    return true;
  };
  std::uint32_t type = 0;
  if (!read_u32(type))
  {
    return std::nullopt;
  }
  if (type == 1001)
  {
    Geodetic g;
    if (!read_point(g) || at != wkb.size())
    {
      return std::nullopt;
    }
    const auto blob = point_z_blob(g);
    return std::vector<std::uint8_t>(blob.begin(), blob.end());
  }
  std::uint32_t count = 0;
  if (type != 1002 || !read_u32(count) || count > (wkb.size() - at) / 24)
  {
    return std::nullopt;
  }
  std::vector<Geodetic> points(count);
  for (Geodetic& g : points)
  {
    if (!read_point(g))
    {
      return std::nullopt;
    }
  }
  if (at != wkb.size())
  {
    return std::nullopt;
  }
  return line_string_z_blob(points);
}

} // namespace

void Project::write_tables(std::span<const std::string_view> tables,
  const std::function<void(std::string_view, std::span<const Column>, const RowSink&)>& fill)
{
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  for (const std::string_view table : tables)
  {
    const std::vector<Column> cols = columns(table);
    std::string list;
    std::string marks;
    for (const Column& c : cols)
    {
      list += fmt::format("{}\"{}\"", list.empty() ? "" : ", ", c.name);
      marks += marks.empty() ? "?" : ", ?";
    }
    Statement insert = p.db.prepare(fmt::format("INSERT INTO \"{}\" ({}) VALUES ({})", table, list, marks));
    const auto bad = [&](const Column& c, std::string_view value, std::string_view expected) {
      return StorageError(fmt::format("{}: table {}, column {}: {} is not {}; nothing was written", p.where(), table,
        c.name, quoted_value(value), expected));
    };
    const RowSink row = [&](std::span<const std::optional<std::string>> values) {
      if (values.size() != cols.size())
      {
        throw StorageError(fmt::format("{}: table {}: a row of {} values (expected {}, one a column); nothing was "
                                       "written",
          p.where(), table, values.size(), cols.size()));
      }
      for (std::size_t i = 0; i < cols.size(); ++i)
      {
        const int k = static_cast<int>(i) + 1;
        const Column& c = cols[i];
        if (!values[i])
        {
          insert.bind_null(k);
          continue;
        }
        const std::string& v = *values[i];
        if (c.type == "INTEGER")
        {
          std::int64_t n = 0;
          const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
          if (ec != std::errc() || end != v.data() + v.size())
          {
            throw bad(c, v, "an integer");
          }
          insert.bind(k, n);
        }
        else if (c.type == "DOUBLE" || c.type == "REAL")
        {
          double d = 0;
          const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), d);
          if (ec != std::errc() || end != v.data() + v.size())
          {
            throw bad(c, v, "a number");
          }
          insert.bind(k, d);
        }
        else if (c.type == "BOOLEAN")
        {
          if (v != "0" && v != "1" && v != "t" && v != "f")
          {
            throw bad(c, v, "a boolean (0, 1, t or f)");
          }
          insert.bind(k, v == "1" || v == "t" ? 1 : 0);
        }
        else if (c.type == "POINT" || c.type == "LINESTRING")
        {
          const auto blob = geometry_blob(v);
          if (!blob)
          {
            throw bad(c, v.substr(0, 40), "the hex of an ISO WKB Point Z or LineString Z");
          }
          insert.bind_blob(k, blob->data(), static_cast<int>(blob->size()));
        }
        else
        {
          insert.bind(k, v);
        }
      }
      insert.run();
      insert.reset();
    };
    fill(table, cols, row);
    detail::touch_contents(p.db, table);
  }
  tx.commit();
}

} // namespace tnav::storage

namespace tnav::storage
{

std::span<const std::string_view> sensor_model_columns()
{
  return detail::kSensorColumns;
}

std::span<const std::string_view> reported_sigma_columns()
{
  return detail::kReportedSigmaColumns;
}

SensorModel sensor_model_of_columns(const std::array<double, 14>& values)
{
  return detail::sensor_model_of(values);
}

} // namespace tnav::storage
