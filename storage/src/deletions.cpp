// Deleting and restoring a shot or sighting (schema 7): the `deletions` log. The observation is
// never changed or removed; each delete or restore appends one entry, and the latest entry of an
// observation (the largest id) decides. The named targets follow through `refresh_named`, the one
// path that writes them.

#include "project_impl.hpp"

#include <fmt/format.h>

#include <optional>
#include <string>
#include <vector>

namespace tnav::storage
{

using detail::Connection;
using detail::Statement;
using detail::Transaction;

std::string Project::Impl::deleted_sql(std::string_view observation_id) const
{
  if (schema < 7)
  {
    return "0";
  }
  return fmt::format("coalesce((SELECT d.action = 'delete' FROM deletions d WHERE d.observation_id = {} "
                     "ORDER BY d.id DESC LIMIT 1), 0)",
    observation_id);
}

std::vector<SightingState> Project::Impl::sightings(
  std::string_view where, std::int64_t key, const std::optional<std::string>& name) const
{
  Statement s = db.prepare(fmt::format(
    "SELECT o.id, o.session_id, se.name, coalesce(t.name, o.name), o.kind, o.time, {} FROM observations o "
    "JOIN sessions se ON se.id = o.session_id LEFT JOIN {} t ON t.observation_id = o.id WHERE {} ORDER BY o.id",
    deleted_sql("o.id"), shot_table(), where));
  s.bind(1, key);
  if (name)
  {
    s.bind(2, *name);
  }
  std::vector<SightingState> out;
  while (s.step())
  {
    SightingState v;
    v.observation_id = s.column_int(0);
    v.session_id = s.column_int(1);
    v.session = s.column_text(2);
    v.name = s.column_text(3);
    v.kind = s.column_text(4) == "reference" ? SightingKind::reference : SightingKind::target;
    v.time = s.column_double(5);
    v.deleted = s.column_int(6) != 0;
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<SightingState> Project::sightings_named(const std::string& session, const std::string& name) const
{
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  std::vector<SightingState> out = impl_->sightings(
    "o.session_id = ?1 AND ((o.kind = 'target' AND t.name = ?2) OR (o.kind = 'reference' AND o.name = ?2))", id, name);
  tx.commit();
  return out;
}

std::optional<SightingState> Project::sighting(std::int64_t observation_id) const
{
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  std::vector<SightingState> out = impl_->sightings("o.id = ?1", observation_id);
  tx.commit();
  return out.empty() ? std::nullopt : std::optional(std::move(out.front()));
}

bool Project::set_deleted(std::int64_t observation_id, bool deleted, const std::string& note)
{
  Impl& p = *impl_;
  p.check_writable();
  Connection& db = p.db;
  Transaction tx(db);
  const std::vector<SightingState> found = p.sightings("o.id = ?1", observation_id);
  if (found.empty())
  {
    throw StorageError(fmt::format("{}: there is no observation {} (expected the id of a shot or sighting)",
      p.where(), observation_id));
  }
  const SightingState& was = found.front();
  if (was.deleted == deleted)
  {
    return false;
  }
  Statement insert =
    db.prepare("INSERT INTO deletions (observation_id, session_id, action, note) VALUES (?, ?, ?, ?)");
  insert.bind(1, observation_id).bind(2, was.session_id).bind(3, deleted ? "delete" : "restore");
  if (note.empty())
  {
    insert.bind_null(4);
  }
  else
  {
    insert.bind(4, note);
  }
  insert.run();
  detail::touch_contents(db, "deletions");
  if (was.kind == SightingKind::target)
  {
    p.refresh_named(was.session_id, std::vector<std::string>{was.name});
    detail::touch_contents(db, "shots");
    detail::touch_contents(db, "targets");
    detail::touch_contents(db, "tracks");
  }
  tx.commit();
  return true;
}

std::vector<DeletionEntry> Project::deletions(const std::optional<std::string>& session) const
{
  std::vector<DeletionEntry> out;
  if (impl_->schema < 7)
  {
    return out;
  }
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  const std::optional<std::int64_t> id = session ? std::optional(impl_->session_id(*session)) : std::nullopt;
  Statement s = impl_->db.prepare(fmt::format("SELECT d.id, d.observation_id, se.name, d.action, d.time, d.note "
                                              "FROM deletions d JOIN sessions se ON se.id = d.session_id {} ORDER BY d.id",
    id ? "WHERE d.session_id = ?" : ""));
  if (id)
  {
    s.bind(1, *id);
  }
  while (s.step())
  {
    DeletionEntry e;
    e.id = s.column_int(0);
    e.observation_id = s.column_int(1);
    e.session = s.column_text(2);
    e.deleted = s.column_text(3) == "delete";
    e.time = s.column_text(4);
    e.note = s.column_optional_text(5).value_or("");
    out.push_back(std::move(e));
  }
  tx.commit();
  return out;
}

} // namespace tnav::storage
