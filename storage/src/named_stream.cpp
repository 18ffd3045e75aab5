// Project::for_each_named_chunk and named_target_count: a session's named targets read a chunk at
// a time (read-only queries; the targets are those of `name_targets`, derive.cpp).

#include "project_impl.hpp"

#include <fmt/format.h>

#include <limits>
#include <unordered_map>
#include <utility>

namespace tnav::storage
{
namespace
{

// Observation ids a chunk covers: a few thousand shots, a few megabytes of rows.
constexpr std::int64_t kChunkIds = 8192;

} // namespace

void Project::for_each_named_chunk(const std::string& session, bool raw, const NamedChunk& each) const
{
  using detail::Statement;
  using detail::Transaction;
  const Impl& p = *impl_;
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  const std::int64_t id = p.session_id(session);
  if (p.schema < 6)
  {
    const std::vector<TargetRow> rows = p.target_rows("WHERE t.session_id = ?", id, raw);
    const std::vector<NamedTarget> named = name_targets(rows);
    (void)each(rows, named);
    tx.commit();
    return;
  }
  // The range of the shots' observation ids (the UNIQUE index of shots.observation_id: two seeks).
  Statement first_q = p.db.prepare("SELECT min(observation_id) FROM shots");
  Statement last_q = p.db.prepare("SELECT max(observation_id) FROM shots");
  const std::optional<std::int64_t> first = first_q.step() ? first_q.column_optional_int(0) : std::nullopt;
  const std::optional<std::int64_t> last = last_q.step() ? last_q.column_optional_int(0) : std::nullopt;
  if (!first || !last)
  {
    tx.commit();
    return;
  }
  // The first and last shot of each name shot in a chunk ("+session_id": the chunk is found by
  // its observation ids, each name's shots through shots_session_name).
  Statement spans = p.db.prepare(
    "SELECT x.name, min(x.observation_id), max(x.observation_id) FROM shots x WHERE x.session_id = ?1 AND x.name IN "
    "(SELECT name FROM shots WHERE +session_id = ?1 AND observation_id >= ?2 AND observation_id < ?3) GROUP BY x.name");
  std::unordered_map<std::string, std::pair<std::int64_t, std::int64_t>> span_of;
  for (std::int64_t lo = *first; lo <= *last; lo += kChunkIds)
  {
    const std::int64_t hi = lo + kChunkIds;
    std::vector<TargetRow> chunk = p.target_rows(
      fmt::format("WHERE +t.session_id = ? AND t.observation_id >= {} AND t.observation_id < {}", lo, hi), id, raw);
    if (chunk.empty())
    {
      continue;
    }
    span_of.clear();
    spans.bind(1, id).bind(2, lo).bind(3, hi);
    while (spans.step())
    {
      span_of.emplace(spans.column_text(0), std::pair(spans.column_int(1), spans.column_int(2)));
    }
    spans.reset();
    // The shots of the targets whose first shot is in the chunk, in the order of their first shots:
    // a target shot only here is its rows of the chunk, one shot again later all its rows, read by name.
    std::vector<TargetRow> rows;
    rows.reserve(chunk.size());
    for (TargetRow& r : chunk)
    {
      const auto [name_first, name_last] = span_of.at(r.name);
      if (name_first < lo)
      {
        continue; // its target came in an earlier chunk
      }
      if (name_last < hi)
      {
        rows.push_back(std::move(r));
      }
      else if (r.observation_id == name_first)
      {
        std::vector<TargetRow> all = p.target_rows("WHERE t.session_id = ? AND t.name = ?", id, raw, r.name);
        std::move(all.begin(), all.end(), std::back_inserter(rows));
      }
    }
    const std::vector<NamedTarget> named = name_targets(rows);
    if (!each(rows, named))
    {
      break;
    }
  }
  tx.commit();
}

void Project::for_each_observation_chunk(
  const std::string& session, const std::function<bool(std::span<const Sighting>)>& each) const
{
  detail::Transaction tx(impl_->db, detail::Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  // As Project::observations reads them, from the id after the last one read (observations_session).
  detail::Statement s = impl_->db.prepare(fmt::format(
    "SELECT id, kind, name, line, {} FROM observations WHERE session_id = ? AND id > ? ORDER BY id LIMIT {}",
    detail::kObservationColumns, kChunkIds));
  std::vector<Sighting> chunk;
  for (std::int64_t after = std::numeric_limits<std::int64_t>::min();;)
  {
    chunk.clear();
    s.bind(1, id).bind(2, after);
    while (s.step())
    {
      after = s.column_int(0);
      Sighting sg;
      sg.kind = s.column_text(1) == "reference" ? SightingKind::reference : SightingKind::target;
      sg.name = s.column_text(2);
      sg.line = static_cast<std::size_t>(s.column_optional_int(3).value_or(0));
      sg.observation = detail::read_observation(s, 4);
      chunk.push_back(std::move(sg));
    }
    s.reset();
    if (chunk.empty() || !each(chunk))
    {
      break;
    }
  }
  tx.commit();
}

std::int64_t Project::named_target_count(const std::string& session) const
{
  detail::Transaction tx(impl_->db, detail::Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  detail::Statement s = impl_->db.prepare(
    fmt::format("SELECT count(*) FROM (SELECT DISTINCT name FROM {} WHERE session_id = ?)", impl_->shot_table()));
  s.bind(1, id);
  const std::int64_t n = s.step() ? s.column_int(0) : 0;
  tx.commit();
  return n;
}

} // namespace tnav::storage
