// Project::import and its stages, in the order it runs them:
//
//   validate_import      the input alone: session name, sigmas, finite values (no file access)
//   import_session       the session, found or created (its frame at the first observer position)
//   TargetChunks         derive: the targets and figures (core shot.hpp), on a worker thread from here on
//   check_names          reference points against the session's; names of targets and references
//   find_duplicates      observations already in the session or earlier in the input
//   write_import         the reference points, observations, observer positions and targets
//
// all in one transaction: on any error nothing is written.

#include "derive.hpp"
#include "project_impl.hpp"

#include <tnav/core/geodesy.hpp>
#include <tnav/core/io/nmea.hpp>
#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

namespace tnav::storage
{

using detail::BatchInsert;
using detail::bind_point;
using detail::Connection;
using detail::Figures;
using detail::kObservationColumns;
using detail::read_observation;
using detail::reported_column_list;
using detail::Statement;
using detail::TargetChunks;
using detail::Transaction;

namespace detail
{

/// What validate_import accepted: the input and the names its messages use.
struct ImportInput
{
  std::span<const Sighting> sightings;
  std::span<const ReferencePoint> references;
  const ImportOptions& options;
  std::string source;     ///< the observations' source, or "(observations)"
  std::string ref_source; ///< the reference points' source, or "(references)"
};

/// The session an import writes to, and what holds for its shots.
struct ImportSession
{
  std::int64_t id = 0;
  bool created = false;
  std::optional<ActiveCalibration> calibration;
  SessionModels models;
  Geodetic origin;
  /// The span of the session's observation ids before the import (max - min + 1; 0: none), at
  /// least its count: how large it is, without counting it.
  std::int64_t observation_span = 0;
};

} // namespace detail

using detail::ImportInput;
using detail::ImportSession;

namespace
{

// What makes two observations the same: kind, name and the eight measured values.
struct ObservationKey
{
  std::string_view kind;
  std::string_view name;
  std::array<double, 8> values{};

  friend bool operator==(const ObservationKey&, const ObservationKey&) = default;
};

ObservationKey key_of(std::string_view kind, std::string_view name, const Observation& o)
{
  return {kind, name,
    {o.time, o.observer.lat, o.observer.lon, o.observer.h, o.attitude.heading, o.attitude.pitch, o.attitude.roll,
      o.range}};
}

// A 64-bit hash of a key; keys that are equal (0 and -0 included) hash alike.
std::uint64_t fingerprint(const ObservationKey& k) noexcept
{
  // The splitmix64 finalizer: every input bit reaches every output bit.
  const auto mix = [](std::uint64_t x) {
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  std::uint64_t h = mix(std::hash<std::string_view>{}(k.name) ^ (std::hash<std::string_view>{}(k.kind) << 1));
  for (const double v : k.values)
  {
    h = mix(h ^ std::bit_cast<std::uint64_t>(v == 0 ? 0.0 : v));
  }
  return h;
}

// Stage 1, validate: what can be checked without the file.
ImportInput validate_import(
  std::span<const Sighting> sightings, std::span<const ReferencePoint> references, const ImportOptions& options)
{
  ImportInput in{sightings, references, options,
    options.source.empty() ? std::string("(observations)") : options.source,
    options.references_source.empty() ? std::string("(references)") : options.references_source};
  if (options.session.empty())
  {
    throw UsageError("the session name is empty (expected a name for the session)");
  }
  if (const auto problem = name_problem(options.session))
  {
    throw UsageError(fmt::format("the session name {} is not a valid name ({}; expected printable UTF-8 text without "
                                 "control characters)",
      quoted_value(options.session), *problem));
  }
  if (sightings.empty() && references.empty())
  {
    throw ParseError(fmt::format("{}: no observations (expected at least one row after the header)", in.source));
  }
  if (!options.reported.empty() && options.reported.size() != sightings.size())
  {
    throw std::invalid_argument(fmt::format("Project::import: {} reported sigmas for {} sightings (expected none or "
                                            "one per sighting)",
      options.reported.size(), sightings.size()));
  }
  for (std::size_t i = 0; i < options.reported.size(); ++i)
  {
    const ShotSigma& r = options.reported[i];
    for (const double v : {r.east, r.north, r.up, r.heading, r.pitch})
    {
      if (v < 0 || std::isinf(v))
      {
        throw ParseError(fmt::format("{}:{}: a reported 1-sigma of {} (expected a finite value >= 0, or none)",
          in.source, sightings[i].line, v));
      }
    }
  }
  for (const Sighting& s : sightings)
  {
    try
    {
      validate_sighting(s);
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{}:{}: column {}", in.source, s.line, e.what()));
    }
  }
  for (const ReferencePoint& r : references)
  {
    try
    {
      validate_reference(r);
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{}: reference point {}: column {}", in.ref_source, quoted_value(r.name), e.what()));
    }
  }
  return in;
}

// Whether an import of `sightings` checks them against the session one lookup at a time in the
// indexes (schema 5) instead of reading the session once: when they are few against the session's
// observations, as the survey shell's one shot is. A lookup costs the same in a session of any size;
// a bulk import reads the session in one pass, cheaper than as many lookups as it has rows.
bool checks_by_lookup(const ImportSession& session, std::size_t sightings)
{
  return 8 * static_cast<std::int64_t>(sightings) < session.observation_span;
}

// Stage 4, names: reference points already in the session must be identical; a name is a
// target's or a reference point's, never both; a reference sighting does not use the name of a
// target observation of the session or of the input. Returns the reference points to add.
std::vector<const ReferencePoint*> check_names(
  const Connection& db, const ImportSession& session, const ImportInput& in, bool look_up)
{
  const std::string& session_name = in.options.session;
  // The session's reference point names: read at once, or looked up one name at a time.
  std::set<std::string, std::less<>> reference_names;
  if (!look_up)
  {
    Statement s = db.prepare("SELECT name FROM reference_points WHERE session_id = ?");
    s.bind(1, session.id);
    while (s.step())
    {
      reference_names.insert(s.column_text(0));
    }
  }
  Statement existing = db.prepare("SELECT lat, lon, h, sigma_m FROM reference_points WHERE session_id = ? AND name = ?");
  std::vector<const ReferencePoint*> added;
  std::map<std::string_view, const ReferencePoint*> earlier; // this input's new ones, by name
  for (const ReferencePoint& r : in.references)
  {
    std::optional<std::array<double, 4>> known;
    if (const auto it = earlier.find(r.name); it != earlier.end())
    {
      const ReferencePoint& e = *it->second;
      known = std::array{e.position.lat, e.position.lon, e.position.h, e.sigma};
    }
    else
    {
      existing.bind(1, session.id).bind(2, r.name);
      if (existing.step())
      {
        known = std::array{
          existing.column_double(0), existing.column_double(1), existing.column_double(2), existing.column_double(3)};
      }
      existing.reset();
    }
    if (known)
    {
      if (*known != std::array{r.position.lat, r.position.lon, r.position.h, r.sigma})
      {
        throw ParseError(fmt::format("{}: reference point '{}' is already in session '{}' at another position "
                                     "(expected the same lat, lon, h and sigma, or a new name)",
          in.ref_source, r.name, session_name));
      }
      continue;
    }
    earlier.emplace(r.name, &r);
    reference_names.insert(r.name);
    added.push_back(&r);
  }
  if (!added.empty())
  {
    // A new reference point may not take the name of a target of the session: shot under it
    // (observations_target_name) or renamed to it.
    Statement target_named = db.prepare(
      "SELECT 1 FROM observations WHERE session_id = ?1 AND kind = 'target' AND name = ?2 "
      "UNION ALL SELECT 1 FROM targets WHERE session_id = ?1 AND name = ?2 LIMIT 1");
    for (const ReferencePoint* r : added)
    {
      target_named.bind(1, session.id).bind(2, r->name);
      const bool taken = target_named.step();
      target_named.reset();
      if (taken)
      {
        throw ParseError(fmt::format("{}: reference point {} uses the name of a target of session '{}' (expected a "
                                     "reference point name that no target uses)",
          in.ref_source, quoted_value(r->name), session_name));
      }
    }
  }
  auto is_reference_point = [&, looked_up = std::map<std::string_view, bool>()](std::string_view name) mutable {
    if (reference_names.contains(name))
    {
      return true;
    }
    if (!look_up)
    {
      return false;
    }
    const auto [it, fresh] = looked_up.try_emplace(name, false);
    if (fresh)
    {
      existing.bind(1, session.id).bind(2, name);
      it->second = existing.step();
      existing.reset();
    }
    return it->second;
  };
  for (const Sighting& s : in.sightings)
  {
    if (s.kind == SightingKind::target && is_reference_point(s.name))
    {
      throw ParseError(fmt::format("{}:{}: column name: '{}' is the name of a reference point of session '{}' "
                                   "(expected a target name that no reference point uses)",
        in.source, s.line, s.name, session_name));
    }
  }
  // A reference sighting's name is looked up among the session's target observations
  // (observations_target_name) and this input's targets.
  if (std::ranges::any_of(in.sightings, [](const Sighting& s) { return s.kind == SightingKind::reference; }))
  {
    std::set<std::string_view> input_targets;
    for (const Sighting& s : in.sightings)
    {
      if (s.kind == SightingKind::target)
      {
        input_targets.insert(s.name);
      }
    }
    Statement target_named =
      db.prepare("SELECT 1 FROM observations WHERE session_id = ? AND kind = 'target' AND name = ? LIMIT 1");
    for (const Sighting& s : in.sightings)
    {
      if (s.kind != SightingKind::reference)
      {
        continue;
      }
      bool taken = input_targets.contains(s.name);
      if (!taken)
      {
        target_named.bind(1, session.id).bind(2, s.name);
        taken = target_named.step();
        target_named.reset();
      }
      if (taken)
      {
        throw ParseError(fmt::format("{}:{}: column name: reference sighting '{}' uses the name of a target of "
                                     "session '{}' (expected a reference point name that no target uses)",
          in.source, s.line, s.name, session_name));
      }
      // A sighting from where the reference point is would stop every calibration of the session.
      std::optional<Geodetic> point;
      if (const auto it = earlier.find(s.name); it != earlier.end())
      {
        point = it->second->position;
      }
      else
      {
        existing.bind(1, session.id).bind(2, s.name);
        if (existing.step())
        {
          point = Geodetic{existing.column_double(0), existing.column_double(1), existing.column_double(2)};
        }
        existing.reset();
      }
      if (point && LocalFrame(s.observation.observer).enu(*point).norm() < 1e-3)
      {
        throw ParseError(fmt::format("{}:{}: columns lat, lon, h: the observer is at reference point {} itself, "
                                     "within 1 mm (expected a sighting of it from a distance)",
          in.source, s.line, quoted_value(s.name)));
      }
    }
  }
  return added;
}

[[noreturn]] void throw_repeat(const ImportInput& in, const Sighting& repeating, std::string_view first_source,
  std::int64_t first_line)
{
  throw ParseError(fmt::format("{}:{}: the observation of '{}' at time {} repeats {} line {} of session '{}' "
                               "(expected each observation once; --allow-duplicates imports it anyway)",
    in.source, repeating.line, repeating.name, format_time_iso8601(repeating.observation.time), first_source,
    first_line, in.options.session));
}

// Stage 5, duplicates: the same kind, name and measured values as an observation already in the
// session or earlier in this input. The error names the first sighting (in input order) that
// repeats one, and the first observation it repeats (the session's, in id order, before the
// input's). With `look_up`, the session's observations of each sighting's kind and name are
// looked up in the indexes (observations_target_name, observations_reference_name) and those at
// its time compared; else the session is read once.
void find_duplicates(const Connection& db, const ImportSession& session, const ImportInput& in, bool look_up)
{
  // The session's observations (when read at once), then this input's, in that order: an
  // observation repeats the first one before it with the same key. Sorting the keys' hashes finds
  // them without a hash table of every key.
  struct Earlier
  {
    std::string kind;
    std::string name;
    Observation observation;
    std::size_t source = 0; // an index into `sources`
    std::int64_t line = 0;
  };
  const std::span<const Sighting> sightings = in.sightings;
  std::vector<std::string> sources{in.source};
  std::map<std::string, std::size_t> source_index{{in.source, 0}};
  std::vector<Earlier> earlier;
  if (!look_up)
  {
    Statement s = db.prepare(fmt::format(
      "SELECT kind, name, {}, source, line FROM observations WHERE session_id = ? ORDER BY id", kObservationColumns));
    s.bind(1, session.id);
    while (s.step())
    {
      const auto [it, fresh] = source_index.emplace(s.column_text(10), sources.size());
      if (fresh)
      {
        sources.push_back(it->first);
      }
      earlier.push_back({s.column_text(0), s.column_text(1), read_observation(s, 2), it->second, s.column_int(11)});
    }
  }
  const std::size_t m = earlier.size();
  const auto key_at = [&](std::size_t i) {
    if (i < m)
    {
      return key_of(earlier[i].kind, earlier[i].name, earlier[i].observation);
    }
    const Sighting& sg = sightings[i - m];
    return key_of(to_string(sg.kind), sg.name, sg.observation);
  };
  std::vector<std::pair<std::uint64_t, std::size_t>> order(m + sightings.size());
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    order[i] = {fingerprint(key_at(i)), i};
  }
  std::sort(order.begin(), order.end());
  // The first sighting of this input that repeats an observation, and the first it repeats.
  std::optional<std::pair<std::size_t, std::size_t>> repeat;
  for (std::size_t a = 0; a < order.size();)
  {
    std::size_t b = a + 1;
    while (b < order.size() && order[b].first == order[a].first)
    {
      ++b;
    }
    for (std::size_t j = a + 1; j < b; ++j)
    {
      if (order[j].second < m)
      {
        continue; // the session's own repeats (imported with --allow-duplicates)
      }
      for (std::size_t k = a; k < j; ++k)
      {
        if (key_at(order[k].second) == key_at(order[j].second))
        {
          if (!repeat || order[j].second < repeat->first)
          {
            repeat = {order[j].second, order[k].second};
          }
          break;
        }
      }
    }
    a = b;
  }
  if (look_up)
  {
    // The sightings up to the first that repeats an earlier one of the input: one of them that
    // repeats an observation of the session comes first (or is that one, and repeats the
    // session's observation first).
    const std::size_t last = repeat ? repeat->first - m : sightings.size();
    const std::string columns = fmt::format("{}, source, line", kObservationColumns);
    Statement targets_at = db.prepare(fmt::format("SELECT {} FROM observations WHERE session_id = ? AND kind = 'target' "
                                                  "AND name = ? AND time = ? ORDER BY id",
      columns));
    Statement references_at = db.prepare(fmt::format("SELECT {} FROM observations WHERE session_id = ? AND "
                                                     "kind = 'reference' AND name = ? AND time = ? ORDER BY id",
      columns));
    for (std::size_t i = 0; i < sightings.size() && i <= last; ++i)
    {
      const Sighting& sg = sightings[i];
      Statement& at = sg.kind == SightingKind::target ? targets_at : references_at;
      at.bind(1, session.id).bind(2, sg.name).bind(3, sg.observation.time);
      const ObservationKey key = key_of(to_string(sg.kind), sg.name, sg.observation);
      while (at.step())
      {
        if (key_of(to_string(sg.kind), sg.name, read_observation(at, 0)) == key)
        {
          throw_repeat(in, sg, at.column_text(8), at.column_int(9));
        }
      }
      at.reset();
    }
  }
  if (repeat)
  {
    const std::size_t first = repeat->second;
    throw_repeat(in, sightings[repeat->first - m], first < m ? sources[earlier[first].source] : in.source,
      first < m ? earlier[first].line : static_cast<std::int64_t>(sightings[first - m].line));
  }
}

// The station (observer set-up) of each sighting, in the order given, continuing the session's
// last one. A sighting with a station label (the `station` column) belongs to the session's
// station of that label, a new one if there is none yet. One without belongs to the station of the
// sighting before it while the observer stays within kStationRadius of where that station began
// and no more than kStationGap passes between them; otherwise it begins a new station. The
// session's `stations` rows are written here.
std::vector<std::int64_t> assign_stations(
  Connection& db, const ImportSession& session, std::span<const Sighting> sightings)
{
  struct Station
  {
    Vector3 ecef = Vector3::Zero();
    Geodetic position;
    double first = 0;
    double last = 0;
    std::int64_t observations = 0;
    std::string label;
    bool stored = false;
    bool touched = false;
  };
  std::map<std::int64_t, Station> stations;
  std::map<std::string, std::int64_t, std::less<>> labelled;
  std::int64_t current = 0; // the station of the sighting before (0: none)
  {
    Statement all = db.prepare("SELECT station, lat, lon, h, first_seconds, last_seconds, observations, label "
                               "FROM stations WHERE session_id = ? ORDER BY station");
    all.bind(1, session.id);
    while (all.step())
    {
      Station st;
      st.position = {all.column_double(1), all.column_double(2), all.column_double(3)};
      st.ecef = to_ecef(st.position);
      st.first = all.column_double(4);
      st.last = all.column_double(5);
      st.observations = all.column_int(6);
      st.label = all.column_optional_text(7).value_or("");
      st.stored = true;
      current = all.column_int(0);
      if (!st.label.empty())
      {
        labelled.emplace(st.label, current);
      }
      stations.emplace(current, std::move(st));
    }
  }
  std::int64_t next = stations.empty() ? 1 : stations.rbegin()->first + 1;
  const auto begin = [&](const Observation& o, std::string label) {
    Station st;
    st.ecef = to_ecef(o.observer);
    st.position = o.observer;
    st.first = st.last = o.time;
    st.label = std::move(label);
    if (!st.label.empty())
    {
      labelled.emplace(st.label, next);
    }
    stations.emplace(next, std::move(st));
    return next++;
  };
  std::vector<std::int64_t> out(sightings.size());
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Sighting& s = sightings[i];
    const Observation& o = s.observation;
    if (!s.station.empty())
    {
      const auto it = labelled.find(s.station);
      current = it != labelled.end() ? it->second : begin(o, s.station);
    }
    else
    {
      const auto it = stations.find(current);
      const bool same = it != stations.end() && (to_ecef(o.observer) - it->second.ecef).norm() <= kStationRadius &&
                        std::abs(o.time - it->second.last) <= kStationGap;
      if (!same)
      {
        current = begin(o, {});
      }
    }
    Station& st = stations.at(current);
    st.first = std::min(st.first, o.time);
    st.last = std::max(st.last, o.time);
    ++st.observations;
    st.touched = true;
    out[i] = current;
  }

  const auto added = static_cast<std::size_t>(
    std::count_if(stations.begin(), stations.end(), [](const auto& st) { return st.second.touched && !st.second.stored; }));
  Statement name = db.prepare("SELECT name FROM sessions WHERE id = ?");
  name.bind(1, session.id);
  const std::string session_name = name.step() ? name.column_text(0) : std::string();
  BatchInsert insert(db,
    "INSERT OR ROLLBACK INTO stations (geom, session_id, session, station, first_time, last_time, first_seconds, "
    "last_seconds, seconds, observations, lat, lon, h, label)",
    14, added);
  Statement update = db.prepare("UPDATE stations SET first_time = ?, last_time = ?, first_seconds = ?, last_seconds = ?, "
                                "seconds = ?, observations = ? WHERE session_id = ? AND station = ?");
  detail::Bounds bounds;
  for (const auto& [number, st] : stations)
  {
    if (!st.touched)
    {
      continue;
    }
    if (st.stored)
    {
      update.bind(1, format_time_iso8601(st.first)).bind(2, format_time_iso8601(st.last));
      update.bind(3, st.first).bind(4, st.last).bind(5, st.last - st.first).bind(6, st.observations);
      update.bind(7, session.id).bind(8, number).run();
      continue;
    }
    bind_point(insert, 1, st.position);
    insert.bind(2, session.id).bind(3, session_name).bind(4, number);
    insert.bind(5, format_time_iso8601(st.first)).bind(6, format_time_iso8601(st.last));
    insert.bind(7, st.first).bind(8, st.last).bind(9, st.last - st.first).bind(10, st.observations);
    insert.bind(11, st.position.lat).bind(12, st.position.lon).bind(13, st.position.h);
    if (st.label.empty())
    {
      insert.bind_null(14);
    }
    else
    {
      insert.bind(14, st.label);
    }
    insert.next();
    bounds.add(st.position.lon, st.position.lat);
  }
  detail::touch_contents_added(db, "stations", bounds);
  return out;
}

// The named targets an import touches, in three kinds. `alone`: the target sightings that are
// their name's only shot, in this input and in the session; each is its named target (name_targets
// makes a name shot once its shot), which write_import writes beside the shot instead of reading it
// back. `fresh`: the names shot several times in this input and never before in the session, each
// the indices of its sightings in input order (the order of their observation ids), sorted by
// name; write_import estimates them from the shots it derived, as name_targets would from the rows
// it writes, and writes each shot with its residual. `others`: the names the session had shots (or
// a target row) of, sorted and unique, for refresh_named. When those are more than refresh_named
// takes one by one, it rewrites the whole session anyway, so none is alone or fresh then.
struct NamedSplit
{
  std::vector<char> alone; // one a sighting
  std::vector<std::vector<std::size_t>> fresh;
  std::vector<std::string> others;
};

NamedSplit split_names(const Connection& db, const ImportSession& session, std::span<const Sighting> sightings)
{
  NamedSplit out;
  out.alone.assign(sightings.size(), 0);
  // The target sightings by the hash of their name, then by name within a hash: the sightings of
  // one name are then together (sorting the hashes took a tenth of what a hash table of the names
  // or sorting the names did, for 2e5 of them).
  std::vector<std::pair<std::uint64_t, std::size_t>> order;
  order.reserve(sightings.size());
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    if (sightings[i].kind == SightingKind::target)
    {
      order.emplace_back(std::hash<std::string_view>{}(sightings[i].name), i);
    }
  }
  std::sort(order.begin(), order.end());
  const auto name_at = [&](std::size_t k) -> std::string_view { return sightings[order[k].second].name; };
  // A session without observations has no shots to look up (shots_session_name otherwise).
  const bool has_shots = session.observation_span > 0;
  // A name with a shot, or a target row (the file edited by another tool may hold one whose shots
  // were renamed), goes to refresh_named, which rewrites it.
  Statement shot_named = db.prepare("SELECT 1 FROM shots WHERE session_id = ?1 AND name = ?2 UNION ALL "
                                    "SELECT 1 FROM targets WHERE session_id = ?1 AND name = ?2 LIMIT 1");
  for (std::size_t a = 0; a < order.size();)
  {
    std::size_t b = a + 1;
    while (b < order.size() && order[b].first == order[a].first)
    {
      ++b;
    }
    if (b - a > 1)
    {
      std::sort(order.begin() + static_cast<std::ptrdiff_t>(a), order.begin() + static_cast<std::ptrdiff_t>(b),
        [&](const auto& x, const auto& y) {
          return std::pair(std::string_view(sightings[x.second].name), x.second) <
                 std::pair(std::string_view(sightings[y.second].name), y.second);
        });
    }
    for (std::size_t c = a; c < b;)
    {
      std::size_t d = c + 1;
      while (d < b && name_at(d) == name_at(c))
      {
        ++d;
      }
      bool before = false;
      if (has_shots)
      {
        shot_named.bind(1, session.id).bind(2, name_at(c));
        before = shot_named.step();
        shot_named.reset();
      }
      if (before)
      {
        out.others.emplace_back(name_at(c));
      }
      else if (d - c == 1)
      {
        out.alone[order[c].second] = 1;
      }
      else
      {
        std::vector<std::size_t>& shots = out.fresh.emplace_back();
        for (std::size_t k = c; k < d; ++k)
        {
          shots.push_back(order[k].second); // in input order: the sort's tie-break
        }
      }
      c = d;
    }
    a = b;
  }
  if (out.others.size() > detail::kRefreshByName)
  {
    out.alone.assign(sightings.size(), 0);
    out.fresh.clear();
    out.others.clear();
    for (std::size_t k = 0; k < order.size(); ++k)
    {
      if (k == 0 || order[k].first != order[k - 1].first || name_at(k) != name_at(k - 1))
      {
        out.others.emplace_back(name_at(k));
      }
    }
  }
  std::sort(out.others.begin(), out.others.end());
  std::ranges::sort(out.fresh, {}, [&](const std::vector<std::size_t>& shots) {
    return std::string_view(sightings[shots.front()].name);
  });
  return out;
}

// The fid the next row of `table` (one of the fixed layer names, AUTOINCREMENT) gets: above every
// fid it holds and every one it ever gave (sqlite_sequence), as SQLite would choose it.
std::int64_t next_fid(const Connection& db, std::string_view table)
{
  Statement s = db.prepare(fmt::format("SELECT max(coalesce((SELECT max(fid) FROM \"{0}\"), 0), "
                                       "coalesce((SELECT seq FROM sqlite_sequence WHERE name = '{0}'), 0)) + 1",
    table));
  s.step();
  return s.column_int(0);
}

// The R-tree entries of the point rows write_import adds, by layer.
struct ImportedEntries
{
  std::vector<detail::RtreeEntry> shots;
  std::vector<detail::RtreeEntry> observer_positions;
  std::vector<detail::RtreeEntry> targets;
};

// The named targets of the fresh names (split_names) from their shots, derived as target_rows
// derives the rows written for them (the raw observation, the reported sigmas, the
// session's models, the shot's set-up), and estimated as name_targets estimates them. Their `rows`
// index the sightings of all the fresh names, group after group.
std::vector<NamedTarget> estimate_fresh(const ImportSession& session, const ImportInput& in,
  std::span<const std::vector<std::size_t>> fresh, std::span<const std::int64_t> stations, std::int64_t first_id)
{
  const std::span<const Sighting> sightings = in.sightings;
  const ImportOptions& options = in.options;
  const auto& cal = session.calibration;
  const LocalFrame frame(session.origin);
  std::vector<NamedTarget> out;
  out.reserve(fresh.size());
  std::vector<TargetShot> shots;
  std::size_t row = 0;
  for (const std::vector<std::size_t>& group : fresh)
  {
    NamedTarget& t = out.emplace_back();
    t.session_id = session.id;
    t.session = options.session;
    t.name = sightings[group.front()].name;
    t.calibrated = cal.has_value();
    if (cal)
    {
      t.calibration_id = cal->first;
    }
    t.has_figures = options.uncertainty;
    shots.clear();
    for (const std::size_t i : group)
    {
      // Validated: each finite, or NaN (stored as NULL, read back as NaN).
      const ShotSigma reported = i < options.reported.size() ? options.reported[i] : ShotSigma{};
      const Sighting& s = sightings[i];
      shots.push_back({derive_shot(s.observation, reported, session.models, t.calibrated, stations[i]),
        setup_key(session.id, stations[i]), static_cast<std::size_t>(first_id + static_cast<std::int64_t>(i)),
        s.motion});
      t.rows.push_back(row++);
    }
    detail::estimate_named(t, shots, frame);
  }
  return out;
}

// Stage 6, write: the new reference points, the observations and their observer positions, then
// the shots as the worker finishes them with the named targets of the sightings `split.alone`
// marks, each shot of a fresh name with its residual, then the fresh names' targets (and tracks),
// and the layers' extents grown by the rows added. The point rows get their fids here, and their
// R-tree entries go to `entries`.
ImportResult write_import(Connection& db, const ImportSession& session, const ImportInput& in,
  std::span<const ReferencePoint* const> new_references, TargetChunks& derived, const NamedSplit& split,
  ImportedEntries& entries)
{
  const std::span<const char> alone = split.alone;
  const std::span<const Sighting> sightings = in.sightings;
  const ImportOptions& options = in.options;
  ImportResult result;
  result.session_id = session.id;
  result.created_session = session.created;
  detail::Bounds target_bounds;
  detail::Bounds observer_bounds;
  detail::Bounds reference_bounds;
  {
    Statement insert = db.prepare("INSERT INTO reference_points (geom, session_id, name, session, lat, lon, h, sigma_m) "
                                  "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    for (const ReferencePoint* r : new_references)
    {
      reference_bounds.add(r->position.lon, r->position.lat);
      bind_point(insert, 1, r->position);
      insert.bind(2, session.id).bind(3, r->name).bind(4, options.session);
      insert.bind(5, r->position.lat).bind(6, r->position.lon).bind(7, r->position.h).bind(8, r->sigma);
      insert.run();
      ++result.references;
    }
  }

  // Observations take explicit ids (this transaction holds the write lock) so that the observer
  // positions and targets can refer to them without reading each one back, and the point layers
  // explicit fids so that their R-tree entries are known. Rows go in 32 to a statement
  // (BatchInsert); a bulk import checks no foreign keys (Project::import), and a conflict rolls the
  // whole transaction back, so SQLite keeps no statement journal for them. Text outlives each
  // batch: the sightings, `times` and `source`.
  const std::int64_t first_id = db.query_int("SELECT coalesce(max(id), 0) + 1 FROM observations").value_or(1);
  const std::int64_t first_observer = next_fid(db, "observer_positions");
  BatchInsert obs(db,
    fmt::format("INSERT OR ROLLBACK INTO observations (id, session_id, kind, name, time, lat, lon, h, heading, "
                "pitch, roll, range, source, line, {}, motion, station)",
      reported_column_list()),
    21, sightings.size());
  BatchInsert observer(db,
    "INSERT OR ROLLBACK INTO observer_positions (fid, geom, session_id, observation_id, session, sighted, time, lat, "
    "lon, h, heading, pitch)",
    12, sightings.size());
  const auto point_entry = [](std::int64_t fid, const Geodetic& g) {
    return detail::RtreeEntry{fid, g.lon, g.lon, g.lat, g.lat};
  };
  entries.observer_positions.reserve(sightings.size());
  std::vector<std::string> times(sightings.size());
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Sighting& s = sightings[i];
    const Observation& o = s.observation;
    const auto id = first_id + static_cast<std::int64_t>(i);
    times[i] = format_time_iso8601(o.time);
    obs.bind(1, id).bind(2, session.id).bind_static(3, to_string(s.kind)).bind_static(4, s.name).bind(5, o.time);
    obs.bind(6, o.observer.lat).bind(7, o.observer.lon).bind(8, o.observer.h);
    obs.bind(9, o.attitude.heading).bind(10, o.attitude.pitch).bind(11, o.attitude.roll).bind(12, o.range);
    obs.bind_static(13, in.source).bind(14, static_cast<std::int64_t>(s.line));
    const ShotSigma r = i < options.reported.size() ? options.reported[i] : ShotSigma{};
    const auto bind_sigma = [&obs](int column, double v) {
      if (std::isfinite(v))
      {
        obs.bind(column, v);
      }
      else
      {
        obs.bind_null(column);
      }
    };
    bind_sigma(15, r.east);
    bind_sigma(16, r.north);
    bind_sigma(17, r.up);
    bind_sigma(18, r.heading);
    bind_sigma(19, r.pitch);
    if (s.motion)
    {
      obs.bind_static(20, to_string(*s.motion));
    }
    else
    {
      obs.bind_null(20);
    }
    if (s.station.empty())
    {
      obs.bind_null(21);
    }
    else
    {
      obs.bind_static(21, s.station);
    }
    obs.next();

    const std::int64_t observer_fid = first_observer + static_cast<std::int64_t>(i);
    observer_bounds.add(o.observer.lon, o.observer.lat);
    entries.observer_positions.push_back(point_entry(observer_fid, o.observer));
    observer.bind(1, observer_fid);
    bind_point(observer, 2, o.observer);
    observer.bind(3, session.id).bind(4, id).bind_static(5, options.session).bind_static(6, s.name);
    observer.bind_static(7, times[i]);
    observer.bind(8, o.observer.lat).bind(9, o.observer.lon).bind(10, o.observer.h);
    observer.bind(11, o.attitude.heading).bind(12, o.attitude.pitch);
    observer.next();
    ++result.observations;
  }

  const LocalFrame frame(session.origin);
  const auto& cal = session.calibration;
  const auto target_count = static_cast<std::size_t>(std::count_if(
    sightings.begin(), sightings.end(), [](const Sighting& s) { return s.kind == SightingKind::target; }));
  const auto named_count = static_cast<std::size_t>(std::count(alone.begin(), alone.end(), 1));
  const std::vector<std::int64_t> stations = assign_stations(db, session, sightings);
  const std::int64_t first_shot = next_fid(db, "shots");
  const std::int64_t first_named = next_fid(db, "targets");
  // The fresh names' estimates, and what became of each of their shots, by sighting (the results'
  // `fid` is the sighting's index until the shot is written).
  const std::vector<NamedTarget> fresh = estimate_fresh(session, in, split.fresh, stations, first_id);
  std::vector<std::int64_t> fresh_sightings;
  for (const std::vector<std::size_t>& group : split.fresh)
  {
    fresh_sightings.insert(fresh_sightings.end(), group.begin(), group.end());
  }
  const std::vector<detail::ShotResult> results = detail::shot_results(fresh, fresh_sightings);
  std::vector<const detail::ShotResult*> result_of(sightings.size(), nullptr);
  for (const detail::ShotResult& r : results)
  {
    result_of[static_cast<std::size_t>(r.fid)] = &r;
  }
  BatchInsert target(db,
    "INSERT OR ROLLBACK INTO shots (fid, geom, session_id, observation_id, name, session, time, lat, lon, h, e, n, u, "
    "calibrated, calibration_id, ce90, le90, sep, station, residual_m, test, flag)",
    22, target_count);
  // A name shot once is its shot, with the numbers stored for it, as refresh_named writes it.
  BatchInsert named(db,
    "INSERT OR ROLLBACK INTO targets (fid, geom, session_id, session, name, motion, motion_given, shots, used, "
    "first_time, last_time, lat, lon, h, e, n, u, ce90, le90, sep, calibrated, calibration_id, chi_square, dof, "
    "chi_square_limit)",
    25, named_count);
  entries.shots.reserve(target_count);
  entries.targets.reserve(named_count);
  detail::Bounds named_bounds;
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Sighting& s = sightings[i];
    if (s.kind != SightingKind::target)
    {
      continue;
    }
    derived.await(i);
    const TargetFix& f = derived.fix(i);
    const Vector3 enu = frame.enu_from_ecef(f.ecef);
    const auto blob = point_z_blob(f.geodetic);
    const int blob_size = static_cast<int>(blob.size());
    const std::int64_t shot_fid = first_shot + static_cast<std::int64_t>(entries.shots.size());
    target_bounds.add(f.geodetic.lon, f.geodetic.lat);
    entries.shots.push_back(point_entry(shot_fid, f.geodetic));
    target.bind(1, shot_fid).bind_blob(2, blob.data(), blob_size);
    target.bind(3, session.id).bind(4, first_id + static_cast<std::int64_t>(i)).bind_static(5, s.name);
    target.bind_static(6, options.session).bind_static(7, times[i]);
    target.bind(8, f.geodetic.lat).bind(9, f.geodetic.lon).bind(10, f.geodetic.h);
    target.bind(11, enu.x()).bind(12, enu.y()).bind(13, enu.z());
    target.bind(14, cal ? 1 : 0);
    if (cal)
    {
      target.bind(15, cal->first);
    }
    else
    {
      target.bind_null(15);
    }
    const Figures* figures = options.uncertainty ? &derived.figures(i) : nullptr;
    if (figures != nullptr)
    {
      target.bind(16, figures->ce90).bind(17, figures->le90).bind(18, figures->sep50);
    }
    else
    {
      target.bind_null(16).bind_null(17).bind_null(18);
    }
    target.bind(19, stations[i]);
    if (const detail::ShotResult* r = result_of[i])
    {
      target.bind(20, r->residual).bind(21, r->test).bind_static(22, r->flag);
    }
    else
    {
      target.bind_null(20).bind_null(21).bind_null(22);
    }
    target.next();
    ++result.targets;
    if (alone[i] == 0)
    {
      continue;
    }
    const std::int64_t named_fid = first_named + static_cast<std::int64_t>(entries.targets.size());
    named_bounds.add(f.geodetic.lon, f.geodetic.lat);
    entries.targets.push_back(point_entry(named_fid, f.geodetic));
    named.bind(1, named_fid).bind_blob(2, blob.data(), blob_size);
    named.bind(3, session.id).bind_static(4, options.session).bind_static(5, s.name);
    named.bind_static(6, to_string(s.motion.value_or(Motion::static_target))).bind(7, s.motion ? 1 : 0);
    named.bind(8, 1).bind(9, 1).bind_static(10, times[i]).bind_static(11, times[i]);
    named.bind(12, f.geodetic.lat).bind(13, f.geodetic.lon).bind(14, f.geodetic.h);
    named.bind(15, enu.x()).bind(16, enu.y()).bind(17, enu.z());
    if (figures != nullptr)
    {
      named.bind(18, figures->ce90).bind(19, figures->le90).bind(20, figures->sep50);
    }
    else
    {
      named.bind_null(18).bind_null(19).bind_null(20);
    }
    named.bind(21, cal ? 1 : 0);
    if (cal)
    {
      named.bind(22, cal->first);
    }
    else
    {
      named.bind_null(22);
    }
    named.bind(23, 0.0).bind(24, 0).bind(25, 0.0);
    named.next();
  }
  detail::Bounds track_bounds;
  detail::write_named(db, fresh, frame, named_bounds, track_bounds);
  detail::touch_contents_added(db, "targets", named_bounds);
  detail::touch_contents_added(db, "tracks", track_bounds);
  // The layers' extents grow by the rows added (no scan of the tables).
  detail::touch_contents_added(db, "shots", target_bounds);
  detail::touch_contents_added(db, "observer_positions", observer_bounds);
  detail::touch_contents_added(db, "reference_points", reference_bounds);
  detail::touch_contents(db, "observations");
  detail::touch_contents(db, "sessions");
  return result;
}

} // namespace

void Project::Impl::find_stations(std::int64_t session)
{
  db.prepare("DELETE FROM stations WHERE session_id = ?").bind(1, session).run();
  std::vector<Sighting> sightings;
  std::vector<std::int64_t> ids;
  {
    Statement s = db.prepare(fmt::format(
      "SELECT id, kind, {}, station FROM observations WHERE session_id = ? ORDER BY id", kObservationColumns));
    s.bind(1, session);
    while (s.step())
    {
      ids.push_back(s.column_int(0));
      Sighting sg;
      sg.kind = s.column_text(1) == "reference" ? SightingKind::reference : SightingKind::target;
      sg.observation = read_observation(s, 2);
      sg.station = s.column_optional_text(10).value_or("");
      sightings.push_back(std::move(sg));
    }
  }
  ImportSession is;
  is.id = session;
  const std::vector<std::int64_t> stations = assign_stations(db, is, sightings);
  Statement update = db.prepare("UPDATE shots SET station = ? WHERE observation_id = ?");
  for (std::size_t i = 0; i < ids.size(); ++i)
  {
    if (sightings[i].kind == SightingKind::target)
    {
      update.bind(1, stations[i]).bind(2, ids[i]).run();
    }
  }
}

// Stage 2, session: found by name (its stored model must be the one given, if any), or created with
// its frame at the first observer position (the first reference point's when there is none). A
// session made by reference points alone moves its frame to the first observer position it gets.
ImportSession Project::Impl::import_session(const ImportInput& in)
{
  const std::span<const Sighting> sightings = in.sightings;
  const ImportOptions& options = in.options;
  ImportSession session;
  Statement find = db.prepare("SELECT id FROM sessions WHERE name = ?");
  find.bind(1, options.session);
  if (find.step())
  {
    session.id = find.column_int(0);
    if (options.sensor_model &&
        detail::sensor_values(*options.sensor_model) != detail::sensor_values(session_model(session.id)))
    {
      throw UsageError(fmt::format("{}: session '{}' was imported with another sensor model (expected the same "
                                   "sensor options as before, or none to use the session's; `tnav sessions --json` "
                                   "shows it)",
        where(), options.session));
    }
    // Two lookups at the ends of the session's range of the observations_session index.
    Statement span = db.prepare("SELECT (SELECT min(id) FROM observations WHERE session_id = ?1), "
                                "(SELECT max(id) FROM observations WHERE session_id = ?1)");
    span.bind(1, session.id);
    span.step();
    if (!span.is_null(0))
    {
      session.observation_span = span.column_int(1) - span.column_int(0) + 1;
    }
    if (!sightings.empty())
    {
      if (session.observation_span == 0)
      {
        const Geodetic& origin = sightings.front().observation.observer;
        db.prepare("UPDATE sessions SET origin_lat = ?, origin_lon = ?, origin_h = ? WHERE id = ?")
          .bind(1, origin.lat)
          .bind(2, origin.lon)
          .bind(3, origin.h)
          .bind(4, session.id)
          .run();
      }
    }
  }
  else
  {
    const Geodetic origin = !sightings.empty() ? sightings.front().observation.observer : in.references.front().position;
    Statement insert = db.prepare(fmt::format("INSERT INTO sessions (name, origin_lat, origin_lon, origin_h, {}) "
                                              "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
      detail::sensor_column_list()));
    insert.bind(1, options.session).bind(2, origin.lat).bind(3, origin.lon).bind(4, origin.h);
    const auto values = detail::sensor_values(options.sensor_model.value_or(SensorModel::paper()));
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      insert.bind(5 + static_cast<int>(i), values[i]);
    }
    insert.run();
    session.id = db.last_insert_rowid();
    session.created = true;
  }
  session.calibration = active(session.id);
  session.models = session_models(session.id, session.calibration);
  session.origin = session_origin(session.id);
  return session;
}

ImportResult Project::import(
  std::span<const Sighting> sightings, std::span<const ReferencePoint> references, const ImportOptions& options)
{
  Impl& p = *impl_;
  p.check_writable();
  const ImportInput in = validate_import(sightings, references, options);
  // A bulk import checks no foreign keys (its rows refer to the ids it assigns, its session and
  // the active calibration) and keeps no statement journal (ForeignKeysOff); it is still one
  // transaction of a fully synced rollback journal, so a failure or a crash leaves the file as
  // it was.
  constexpr std::size_t kBulk = 256;
  const bool bulk = sightings.size() + references.size() >= kBulk;
  std::optional<detail::ForeignKeysOff> unchecked;
  // A bulk import's index entries land all over its indexes (a survey shoots its targets in turn,
  // so consecutive shots go to other names' places in the name indexes), and its R-trees' nodes
  // are touched again and again while they are filled: a larger page cache for the whole import
  // (64 MiB), restored after it, or each insert past the default 2 MiB reads its pages back.
  std::optional<detail::PageCache> cache;
  if (bulk)
  {
    unchecked.emplace(p.db);
    cache.emplace(p.db, 64 * 1024);
  }
  Transaction tx(p.db);
  const ImportSession session = p.import_session(in);
  // Derive: the targets, positioned with the session's active calibration, and their figures under
  // the model of each shot, computed on a worker thread from here on while this one checks the
  // input and writes the observations and observer positions.
  TargetChunks derived(sightings, session.models, options.reported, options.uncertainty);
  const bool look_up = checks_by_lookup(session, sightings.size());
  const std::vector<const ReferencePoint*> new_references = check_names(p.db, session, in, look_up);
  if (!options.allow_duplicates)
  {
    find_duplicates(p.db, session, in, look_up);
  }
  // A bulk import indexes its rows in the R-trees at the end, one statement a layer.
  static constexpr std::string_view kLayers[] = {"shots", "observer_positions", "targets", "stations", "tracks",
    "reference_points"};
  std::vector<detail::DeferredRtree> deferred =
    bulk ? detail::defer_rtree_inserts(p.db, kLayers) : std::vector<detail::DeferredRtree>{};
  // The named targets the import touched: those shot once are written with their shots, the
  // others estimated from all their shots.
  const NamedSplit split = split_names(p.db, session, sightings);
  ImportedEntries entries;
  const ImportResult result = write_import(p.db, session, in, new_references, derived, split, entries);
  p.refresh_named(session.id, split.others);
  if (!deferred.empty())
  {
    for (detail::DeferredRtree& d : deferred)
    {
      std::vector<detail::RtreeEntry>* added = d.table == "shots"                ? &entries.shots
                                               : d.table == "observer_positions" ? &entries.observer_positions
                                               : d.table == "targets"            ? &entries.targets
                                                                                 : nullptr;
      if (added != nullptr)
      {
        d.added = std::move(*added);
        d.known = true;
      }
    }
    detail::resume_rtree_inserts(p.db, deferred);
  }
  // A calibration with set-ups of its own corrects each shot by its set-up's, known only now that
  // the rows are written (TargetChunks applied the session's).
  if (session.models.calibration && !session.models.calibration->stations.empty())
  {
    p.recompute(session.id);
  }
  tx.commit();
  p.counted(session.id, {result.observations, result.targets, result.references});
  return result;
}

} // namespace tnav::storage
