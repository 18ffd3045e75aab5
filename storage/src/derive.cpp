#include "derive.hpp"

#include "project_impl.hpp"

#include <tnav/core/batch.hpp>
#include <tnav/core/named_target.hpp>
#include <tnav/core/time.hpp>
#include <tnav/storage/geometry.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/uncertainty.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>

namespace tnav::storage
{

using detail::bind_point;
using detail::Figures;
using detail::kObservationColumns;
using detail::position_all;
using detail::read_observation;
using detail::read_reported;
using detail::reported_column_list;
using detail::Statement;

namespace detail
{
namespace
{

// The figures of each target under `model`: the covariance kernel, then the batch figures, on
// `threads` threads (0: every hardware thread).
void compute_figures(
  std::span<const Observation> corrected, std::span<Figures> figures, const SensorModel& model, unsigned threads = 0)
{
  const std::size_t n = corrected.size();
  if (n == 0)
  {
    return;
  }
  const BatchOptions batch{.threads = threads};
  // Columns: heading, pitch, range in; the six covariance entries; the three figures.
  std::vector<double> col(12 * n);
  const auto column = [&](std::size_t k) { return std::span(col.data() + k * n, n); };
  for (std::size_t i = 0; i < n; ++i)
  {
    col[i] = corrected[i].attitude.heading;
    col[n + i] = corrected[i].attitude.pitch;
    col[2 * n + i] = corrected[i].range;
  }
  ObservationColumns in;
  in.heading = column(0);
  in.pitch = column(1);
  in.range = column(2);
  const CovarianceColumns cov{column(3), column(4), column(5), column(6), column(7), column(8)};
  target_covariance(in, model, cov, batch);
  const FigureColumns out{column(9), column(10), column(11)};
  accuracy_figures(cov, out, batch);
  for (std::size_t i = 0; i < n; ++i)
  {
    figures[i] = {out.ce90[i], out.le90[i], out.sep50[i]};
  }
}

bool reported_anything(const ShotSigma& r)
{
  return std::isfinite(r.east) || std::isfinite(r.north) || std::isfinite(r.up) || std::isfinite(r.heading) ||
         std::isfinite(r.pitch);
}

// The figures of the shots whose stream reported 1-sigmas, each under its own model (core
// `shot_model`: the session's, with those in place of its random parts), one at a time; of every
// shot when the model depends on the shot's time or set-up (a tracked calibration, one with set-ups
// of their own: `stations` gives each shot's, empty when none is known). `reported` may be
// shorter than `corrected` (no sigmas for the rest).
void apply_reported(std::span<const Observation> corrected, std::span<const ShotSigma> reported,
  std::span<const std::int64_t> stations, const SessionModels& models, bool calibrated, std::span<Figures> figures)
{
  const bool varies = shot_model_varies(models, calibrated);
  const std::size_t n = varies ? corrected.size() : std::min(reported.size(), corrected.size());
  for (std::size_t i = 0; i < n; ++i)
  {
    const ShotSigma sigma = i < reported.size() ? reported[i] : ShotSigma{};
    if (varies || reported_anything(sigma))
    {
      const std::int64_t station = i < stations.size() ? stations[i] : 0;
      figures[i] = shot_figures({corrected[i], shot_model(models, sigma, calibrated, corrected[i].time, station)});
    }
  }
}

} // namespace

void position_all(std::span<const Observation> corrected, std::span<const ShotSigma> reported,
  std::span<const std::int64_t> stations, const SessionModels& models, bool calibrated, std::vector<TargetFix>& fixes,
  std::vector<Figures>& figures)
{
  fixes.resize(corrected.size());
  locate(corrected, std::span(fixes), BatchOptions{.threads = 0});
  figures.assign(corrected.size(), Figures{});
  if (!shot_model_varies(models, calibrated))
  {
    compute_figures(corrected, figures, shot_model(models, ShotSigma{}, calibrated, 0, 0));
  }
  apply_reported(corrected, reported, stations, models, calibrated, figures);
}

TargetChunks::TargetChunks(std::span<const Sighting> sightings, const SessionModels& models,
  std::span<const ShotSigma> reported, bool uncertainty)
  : sightings_(sightings)
  , models_(models)
  , calibrated_(shot_is_calibrated(models, false))
  , model_(shot_model(models, ShotSigma{}, calibrated_, 0, 0))
  , reported_(reported)
  , uncertainty_(uncertainty)
  , chunks_((sightings.size() + kChunk - 1) / kChunk)
  , chunk_(std::make_unique<Chunk[]>(chunks_))
  , worker_([this] {
    while (claim())
    {
    }
  })
{
}

void TargetChunks::await(std::size_t i)
{
  Chunk& chunk = chunk_[i / kChunk];
  while (chunk.state.load(std::memory_order_acquire) == kPending)
  {
    if (!claim())
    {
      chunk.state.wait(kPending, std::memory_order_acquire);
    }
  }
  if (chunk.state.load(std::memory_order_acquire) == kFailed)
  {
    std::rethrow_exception(chunk.error);
  }
}

bool TargetChunks::claim()
{
  const std::size_t c = next_.fetch_add(1);
  if (c >= chunks_)
  {
    return false;
  }
  const std::size_t begin = c * kChunk;
  const std::size_t m = std::min(kChunk, sightings_.size() - begin);
  Chunk& chunk = chunk_[c];
  int state = kDone;
  try
  {
    std::vector<Observation> in(m);
    for (std::size_t k = 0; k < m; ++k)
    {
      const Observation& raw = sightings_[begin + k].observation;
      in[k] = corrected_observation(models_, raw, calibrated_, 0);
    }
    chunk.fixes.resize(m);
    locate(in, std::span(chunk.fixes), BatchOptions{.threads = 1});
    chunk.figures.resize(m);
    if (uncertainty_)
    {
      if (!shot_model_varies(models_, calibrated_))
      {
        compute_figures(in, chunk.figures, model_, 1);
      }
      const std::span<const ShotSigma> reported =
        begin < reported_.size() ? reported_.subspan(begin, std::min(m, reported_.size() - begin))
                                 : std::span<const ShotSigma>{};
      apply_reported(in, reported, {}, models_, calibrated_, chunk.figures);
    }
  }
  catch (...)
  {
    chunk.error = std::current_exception();
    state = kFailed;
  }
  chunk.state.store(state, std::memory_order_release);
  chunk.state.notify_all();
  return true;
}

void estimate_named(NamedTarget& target, std::span<const TargetShot> shots, const LocalFrame& frame)
{
  target.estimate = estimate_target(shots, frame);
  target.enu = frame.enu_from_ecef(target.estimate.fix.ecef);
}

std::vector<ShotResult> shot_results(std::span<const NamedTarget> named, std::span<const std::int64_t> fids)
{
  std::vector<ShotResult> out;
  for (const NamedTarget& t : named)
  {
    if (t.rows.size() < 2)
    {
      continue; // a name shot once is its shot: no residual
    }
    for (std::size_t k = 0; k < t.rows.size(); ++k)
    {
      const ShotOutcome& o = t.estimate.outcomes[k];
      out.push_back({fids[t.rows[k]], o.residual_enu.norm(), o.test,
        o.use == ShotUse::blunder ? "blunder" : o.use == ShotUse::gated ? "gated" : "used"});
    }
  }
  return out;
}

void write_named(Connection& db, std::span<const NamedTarget> named, const LocalFrame& frame, Bounds& target_bounds,
  Bounds& track_bounds)
{
  Statement insert = db.prepare(
    "INSERT INTO targets (geom, session_id, session, name, motion, motion_given, shots, used, first_time, last_time, "
    "lat, lon, h, e, n, u, ce90, le90, sep, calibrated, calibration_id, chi_square, dof, chi_square_limit) "
    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  Statement track = db.prepare(
    "INSERT INTO tracks (geom, session_id, session, name, start_time, end_time, shots, gated, mean_speed, max_speed, "
    "last_speed, last_course) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const NamedTarget& t : named)
  {
    const TargetEstimate& e = t.estimate;
    const Geodetic& g = e.fix.geodetic;
    target_bounds.add(g.lon, g.lat);
    bind_point(insert, 1, g);
    insert.bind(2, t.session_id).bind(3, t.session).bind(4, t.name).bind(5, to_string(e.motion));
    insert.bind(6, e.motion_given ? 1 : 0).bind(7, static_cast<std::int64_t>(e.shots));
    insert.bind(8, static_cast<std::int64_t>(e.used));
    insert.bind(9, format_time_iso8601(e.first_time)).bind(10, format_time_iso8601(e.last_time));
    insert.bind(11, g.lat).bind(12, g.lon).bind(13, g.h);
    insert.bind(14, t.enu.x()).bind(15, t.enu.y()).bind(16, t.enu.z());
    if (t.has_figures)
    {
      insert.bind(17, e.figures.ce90).bind(18, e.figures.le90).bind(19, e.figures.sep50);
    }
    else
    {
      insert.bind_null(17).bind_null(18).bind_null(19);
    }
    insert.bind(20, t.calibrated ? 1 : 0);
    if (t.calibration_id)
    {
      insert.bind(21, *t.calibration_id);
    }
    else
    {
      insert.bind_null(21);
    }
    insert.bind(22, e.chi_square).bind(23, static_cast<std::int64_t>(e.dof)).bind(24, e.chi_square_limit);
    insert.run();
    if (e.track && !e.track->smoothed.empty())
    {
      std::vector<Geodetic> line;
      double sum = 0;
      double max = 0;
      for (const TrackEpoch& epoch : e.track->smoothed)
      {
        line.push_back(to_geodetic(frame.ecef_from_enu(epoch.position_enu())));
        track_bounds.add(line.back().lon, line.back().lat);
        sum += epoch.speed();
        max = std::max(max, epoch.speed());
      }
      if (line.size() == 1)
      {
        line.push_back(line.front()); // a LineString has at least two points
      }
      const auto blob = line_string_z_blob(line);
      track.bind_blob(1, blob.data(), static_cast<int>(blob.size()));
      track.bind(2, t.session_id).bind(3, t.session).bind(4, t.name);
      track.bind(5, format_time_iso8601(e.first_time)).bind(6, format_time_iso8601(e.last_time));
      track.bind(7, static_cast<std::int64_t>(e.shots)).bind(8, static_cast<std::int64_t>(e.track->gated));
      const TrackEpoch& last = e.track->smoothed.back();
      track.bind(9, sum / static_cast<double>(e.track->smoothed.size())).bind(10, max).bind(11, last.speed());
      if (std::isfinite(last.course()))
      {
        track.bind(12, last.course());
      }
      else
      {
        track.bind_null(12);
      }
      track.run();
    }
  }
}

} // namespace detail

std::int64_t Project::Impl::recompute(std::int64_t session)
{
  const auto cal = active(session);
  const SessionModels models = session_models(session, cal);
  const bool calibrated = shot_is_calibrated(models, false);
  const LocalFrame frame(session_origin(session));
  Statement read = db.prepare(fmt::format(
    "SELECT id, {}, {} FROM observations WHERE session_id = ? AND kind = 'target' ORDER BY id", kObservationColumns,
    reported_column_list()));
  read.bind(1, session);
  // The set-up of each shot, for a calibration with set-ups of its own.
  std::map<std::int64_t, std::int64_t> station_of;
  if (calibrated && !models.calibration->stations.empty())
  {
    Statement st = db.prepare("SELECT observation_id, station FROM shots WHERE session_id = ?");
    st.bind(1, session);
    while (st.step())
    {
      station_of.emplace(st.column_int(0), st.column_optional_int(1).value_or(0));
    }
  }
  std::vector<std::int64_t> ids;
  std::vector<std::int64_t> stations;
  std::vector<Observation> obs;
  std::vector<ShotSigma> reported;
  while (read.step())
  {
    ids.push_back(read.column_int(0));
    const auto at = station_of.find(ids.back());
    stations.push_back(at == station_of.end() ? 0 : at->second);
    obs.push_back(corrected_observation(models, read_observation(read, 1), calibrated, stations.back()));
    reported.push_back(read_reported(read, 9));
  }
  std::vector<TargetFix> fixes;
  std::vector<Figures> figures;
  position_all(obs, reported, stations, models, calibrated, fixes, figures);
  Statement update = db.prepare("UPDATE shots SET geom = ?, lat = ?, lon = ?, h = ?, e = ?, n = ?, u = ?, "
                                "calibrated = ?, calibration_id = ?, ce90 = ?, le90 = ?, sep = ? "
                                "WHERE observation_id = ?");
  for (std::size_t i = 0; i < ids.size(); ++i)
  {
    const TargetFix& f = fixes[i];
    const Vector3 enu = frame.enu_from_ecef(f.ecef);
    bind_point(update, 1, f.geodetic);
    update.bind(2, f.geodetic.lat).bind(3, f.geodetic.lon).bind(4, f.geodetic.h);
    update.bind(5, enu.x()).bind(6, enu.y()).bind(7, enu.z());
    update.bind(8, cal ? 1 : 0);
    if (cal)
    {
      update.bind(9, cal->first);
    }
    else
    {
      update.bind_null(9);
    }
    update.bind(10, figures[i].ce90).bind(11, figures[i].le90).bind(12, figures[i].sep50);
    update.bind(13, ids[i]);
    update.run();
  }
  detail::touch_contents(db, "shots");
  refresh_named(session, std::nullopt);
  return static_cast<std::int64_t>(ids.size());
}

std::vector<TargetRow> Project::Impl::target_rows(
  std::string_view where, std::optional<std::int64_t> key, bool raw, const std::optional<std::string>& name) const
{
  const Impl& p = *this;
  const std::string uncertainty = p.schema >= 2 ? "t.ce90, t.le90, t.sep" : "NULL, NULL, NULL";
  const bool with_reported = p.schema >= 4;
  std::string reported_columns;
  if (with_reported)
  {
    for (const std::string_view column : detail::kReportedSigmaColumns)
    {
      reported_columns += fmt::format(", o.{}", column);
    }
  }
  const int extra = 16 + 8 + (with_reported ? 5 : 0);
  Statement s = db.prepare(fmt::format(
    "SELECT t.fid, t.observation_id, t.name, t.session, t.lat, t.lon, t.h, t.e, t.n, t.u, {}, t.calibrated, "
    "t.calibration_id, t.session_id, o.time, o.lat, o.lon, o.h, o.heading, o.pitch, o.roll, o.range{}, {}, {} "
    "FROM {} t JOIN observations o ON o.id = t.observation_id {} ORDER BY t.observation_id",
    uncertainty, reported_columns, p.schema >= 6 ? "t.station, o.motion" : "0, NULL", deleted_sql("t.observation_id"),
    shot_table(), where));
  if (key)
  {
    s.bind(1, *key);
  }
  if (name)
  {
    s.bind(2, *name);
  }
  // What holds for each session's shots (core shot.hpp), read once a session.
  struct SessionState
  {
    SessionModels models;
    LocalFrame frame;
  };
  std::map<std::int64_t, SessionState> states;
  std::vector<TargetRow> out;
  while (s.step())
  {
    TargetRow t;
    t.fid = s.column_int(0);
    t.observation_id = s.column_int(1);
    t.name = s.column_text(2);
    t.session = s.column_text(3);
    t.position = {s.column_double(4), s.column_double(5), s.column_double(6)};
    t.enu = Vector3(s.column_double(7), s.column_double(8), s.column_double(9));
    t.ce90 = s.column_optional_double(10);
    t.le90 = s.column_optional_double(11);
    t.sep = s.column_optional_double(12);
    t.calibrated = s.column_int(13) != 0;
    t.calibration_id = s.column_optional_int(14);
    t.session_id = s.column_int(15);
    t.observation = read_observation(s, 16);
    t.time = t.observation.time;
    if (with_reported)
    {
      t.reported = read_reported(s, 24);
    }
    t.station = s.column_optional_int(extra).value_or(0);
    t.setup = setup_key(t.session_id, t.station);
    if (const auto motion = s.column_optional_text(extra + 1))
    {
      t.motion = parse_motion(*motion);
    }
    t.deleted = s.column_int(extra + 2) != 0;
    auto state = states.find(t.session_id);
    if (state == states.end())
    {
      state = states
                .emplace(t.session_id,
                  SessionState{p.session_models(t.session_id, p.active(t.session_id)),
                    LocalFrame(p.session_origin(t.session_id))})
                .first;
    }
    if (raw)
    {
      t.calibrated = false;
      t.calibration_id.reset();
    }
    t.shot = derive_shot(t.observation, t.reported, state->second.models, t.calibrated, t.station);
    t.session_origin = state->second.frame.origin();
    out.push_back(std::move(t));
  }
  if (raw)
  {
    // Through the batch path, as import and recompute position them, a session at a time.
    for (const auto& [sid, state] : states)
    {
      std::vector<std::size_t> rows;
      std::vector<Observation> obs;
      std::vector<ShotSigma> reported;
      for (std::size_t i = 0; i < out.size(); ++i)
      {
        if (out[i].session_id == sid)
        {
          rows.push_back(i);
          obs.push_back(out[i].shot.corrected);
          reported.push_back(out[i].reported);
        }
      }
      std::vector<TargetFix> fixes;
      std::vector<Figures> figures;
      position_all(obs, reported, {}, state.models, false, fixes, figures);
      for (std::size_t k = 0; k < rows.size(); ++k)
      {
        TargetRow& t = out[rows[k]];
        t.position = fixes[k].geodetic;
        t.enu = state.frame.enu_from_ecef(fixes[k].ecef);
        if (t.ce90)
        {
          t.ce90 = figures[k].ce90;
          t.le90 = figures[k].le90;
          t.sep = figures[k].sep50;
        }
      }
    }
  }
  return out;
}

EstimateErrors row_errors(const TargetRow& row)
{
  return row.errors ? *row.errors : shot_errors(shot_terms(row.shot, row.setup));
}

std::vector<NamedTarget> name_targets(std::span<const TargetRow> rows)
{
  std::map<std::pair<std::int64_t, std::string_view>, std::size_t> index;
  std::vector<NamedTarget> out;
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    const TargetRow& r = rows[i];
    if (r.deleted)
    {
      continue; // a deleted shot is in no target's estimate
    }
    const auto [it, added] = index.try_emplace({r.session_id, r.name}, out.size());
    if (added)
    {
      NamedTarget t;
      t.session_id = r.session_id;
      t.session = r.session;
      t.name = r.name;
      t.calibrated = r.calibrated;
      t.calibration_id = r.calibration_id;
      out.push_back(std::move(t));
    }
    out[it->second].rows.push_back(i);
  }
  for (NamedTarget& t : out)
  {
    TargetEstimate& e = t.estimate;
    t.has_figures = std::all_of(t.rows.begin(), t.rows.end(), [&](std::size_t i) { return rows[i].ce90.has_value(); });
    if (t.rows.size() == 1)
    {
      // The target is its shot, with the numbers stored for it.
      const TargetRow& r = rows[t.rows.front()];
      e.motion = r.motion.value_or(Motion::static_target);
      e.motion_given = r.motion.has_value();
      e.shots = e.used = 1;
      e.first_time = e.last_time = r.time;
      e.fix.geodetic = r.position;
      e.fix.ecef = to_ecef(r.position);
      e.covariance = shot_covariance(r.shot);
      e.errors = shot_errors(shot_terms(r.shot, r.setup));
      e.figures = {r.ce90.value_or(0), r.le90.value_or(0), r.sep.value_or(0)};
      e.outcomes.assign(1, ShotOutcome{});
      t.enu = r.enu;
      continue;
    }
    std::vector<TargetShot> shots;
    shots.reserve(t.rows.size());
    for (const std::size_t i : t.rows)
    {
      const TargetRow& r = rows[i];
      shots.push_back({r.shot, r.setup, r.observation_id > 0 ? static_cast<std::size_t>(r.observation_id) : 0, r.motion});
    }
    detail::estimate_named(t, shots, LocalFrame(rows[t.rows.front()].session_origin));
  }
  return out;
}

void Project::Impl::refresh_named(std::int64_t session, const std::optional<std::vector<std::string>>& names)
{
  const bool whole = !names || names->size() > detail::kRefreshByName;
  std::vector<std::string> estimated; // the names estimated here, from their rows
  if (whole)
  {
    db.prepare("DELETE FROM targets WHERE session_id = ?").bind(1, session).run();
    db.prepare("DELETE FROM tracks WHERE session_id = ?").bind(1, session).run();
    db.prepare("UPDATE shots SET residual_m = NULL, test = NULL, flag = NULL WHERE session_id = ? AND flag NOT NULL")
      .bind(1, session)
      .run();
    // A name shot once is its shot, with the numbers stored for it (name_targets does the same):
    // one statement for all of them, in observation order (the unique index on observation_id),
    // each probing the session-and-name index for a second shot.
    db.prepare(
        "INSERT INTO targets (geom, session_id, session, name, motion, motion_given, shots, used, first_time, "
        "last_time, lat, lon, h, e, n, u, ce90, le90, sep, calibrated, calibration_id, chi_square, dof, "
        "chi_square_limit) "
        "SELECT s.geom, s.session_id, s.session, s.name, coalesce(o.motion, 'static'), o.motion IS NOT NULL, 1, 1, "
        "s.time, s.time, s.lat, s.lon, s.h, s.e, s.n, s.u, s.ce90, s.le90, s.sep, s.calibrated, s.calibration_id, "
        "0, 0, 0 FROM shots s JOIN observations o ON o.id = s.observation_id WHERE +s.session_id = ?1 AND NOT EXISTS "
        "(SELECT 1 FROM shots x WHERE x.session_id = ?1 AND x.name = s.name AND x.fid != s.fid) AND NOT " +
        deleted_sql("s.observation_id") + " ORDER BY s.observation_id")
      .bind(1, session)
      .run();
    Statement several =
      db.prepare("SELECT name FROM shots WHERE session_id = ? GROUP BY name HAVING count(*) > 1 ORDER BY min(observation_id)");
    several.bind(1, session);
    while (several.step())
    {
      estimated.push_back(several.column_text(0));
    }
  }
  else
  {
    Statement drop_target = db.prepare("DELETE FROM targets WHERE session_id = ? AND name = ?");
    Statement drop_track = db.prepare("DELETE FROM tracks WHERE session_id = ? AND name = ?");
    Statement clear = db.prepare(
      "UPDATE shots SET residual_m = NULL, test = NULL, flag = NULL WHERE session_id = ? AND name = ? AND flag NOT NULL");
    for (const std::string& name : *names)
    {
      drop_target.bind(1, session).bind(2, name).run();
      drop_track.bind(1, session).bind(2, name).run();
      clear.bind(1, session).bind(2, name).run();
      estimated.push_back(name);
    }
  }
  std::vector<TargetRow> rows;
  if (whole)
  {
    // One pass over the session's shots in observation order (a query a name would read each
    // name's shots from pages all over the file: a survey's shots of one target are far apart).
    rows = target_rows("WHERE t.session_id = ?1 AND t.name IN (SELECT name FROM shots WHERE session_id = ?1 GROUP BY "
                       "name HAVING count(*) > 1)",
      session, false);
  }
  else
  {
    for (const std::string& name : estimated)
    {
      std::vector<TargetRow> some = target_rows("WHERE t.session_id = ? AND t.name = ?", session, false, name);
      std::move(some.begin(), some.end(), std::back_inserter(rows));
    }
  }
  const std::vector<NamedTarget> named = name_targets(rows);
  std::vector<std::int64_t> fids;
  fids.reserve(rows.size());
  for (const TargetRow& r : rows)
  {
    fids.push_back(r.fid);
  }
  detail::Bounds target_bounds;
  detail::Bounds track_bounds;
  detail::write_named(db, named, LocalFrame(session_origin(session)), target_bounds, track_bounds);
  std::vector<detail::ShotResult> results = detail::shot_results(named, fids);
  // Each shot's residual, in the shots' order: a survey shoots its targets in turn, so one target's
  // shots are far apart in the table, and updated target by target every update would land on
  // another page.
  std::ranges::sort(results, {}, &detail::ShotResult::fid);
  Statement residual = db.prepare("UPDATE shots SET residual_m = ?, test = ?, flag = ? WHERE fid = ?");
  for (const detail::ShotResult& o : results)
  {
    residual.bind(1, o.residual).bind(2, o.test).bind(3, o.flag).bind(4, o.fid).run();
  }
  // The deleted shots keep their rows in `shots`, flagged (no residual: they are in no estimate).
  Statement deleted = db.prepare(fmt::format(
    "UPDATE shots SET flag = 'deleted' WHERE session_id = ?1 AND {} AND {}", whole ? "1" : "name = ?2",
    deleted_sql("shots.observation_id")));
  for (std::size_t i = 0; i < (whole ? 1 : estimated.size()); ++i)
  {
    deleted.bind(1, session);
    if (!whole)
    {
      deleted.bind(2, estimated[i]);
    }
    deleted.run();
  }
  if (whole)
  {
    detail::touch_contents(db, "targets");
    detail::touch_contents(db, "tracks");
  }
  else
  {
    detail::touch_contents_added(db, "targets", target_bounds);
    detail::touch_contents_added(db, "tracks", track_bounds);
  }
}

std::vector<NamedTarget> Project::named_targets(const std::optional<std::string>& session, bool raw) const
{
  const std::vector<TargetRow> rows = targets(session, raw);
  return name_targets(rows);
}

} // namespace tnav::storage
