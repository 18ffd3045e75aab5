#include <tnav/ops/targets.hpp>

#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>

#include <tnav/core/calibration.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/track.hpp>

#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <cmath>
#include <iostream>

namespace tnav::ops
{

void define_targets(CLI::App& cmd, TargetsOptions& o, Front front)
{
  cmd.description(front == Front::subcommand
      ? "List the targets of a project (positions, uncertainty, calibration)"
      : "List the session's named targets (static ones adjusted from all their shots, moving ones at their latest "
        "smoothed fix) and reference points");
  add_project_arguments(cmd, o.file, o.session, front);
  cmd.add_flag("--raw", o.raw, "Positions and figures from the raw observations, without calibration");
  cmd.add_flag("--json", o.json,
    "Print a JSON array, one object per named target: name, session, time, lat, lon, h, enu, ce90, le90, sep, "
    "calibrated, calibration_id, motion, motion_given, shots, used, first_time, last_time, chi_square, dof, "
    "chi_square_limit");
  cmd.add_flag("--shots", o.shots,
    "List every shot instead of one row per named target, the deleted ones too (JSON: the keys of a target, with "
    "station, observation_id, residual_m, test and flag)");
  cmd.add_option("--track", o.track,
       "List the track of target NAME: its shots through a constant-velocity Kalman filter and smoother, with speed "
       "and course and their 1-sigma (JSON: filtered and smoothed epochs)")
    ->type_name("NAME");
  add_crs_options(cmd, o.crs);
  add_display_options(cmd);
}

namespace
{

std::string figure(const std::optional<double>& v)
{
  return v ? fmt::format("{:.3f}", *v) : std::string("-");
}

nlohmann::ordered_json epoch_json(const TrackEpoch& e, const LocalFrame& frame, const CrsOutput* crs)
{
  const Geodetic g = frame.geodetic(e.position_enu());
  const auto number_or_null = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  const Matrix3 p = e.covariance.topLeftCorner<3, 3>();
  nlohmann::ordered_json j{{"time", format_time_iso8601(e.time)}, {"lat", g.lat}, {"lon", g.lon}, {"h", g.h},
    {"enu", json_array(e.position_enu())}, {"velocity_enu", json_array(e.velocity_enu())},
    {"sigma_enu", json_array(Vector3(std::sqrt(p(0, 0)), std::sqrt(p(1, 1)), std::sqrt(p(2, 2))))},
    {"speed", e.speed()}, {"speed_sigma", e.speed_sigma()}, {"course", number_or_null(e.course())},
    {"course_sigma", number_or_null(e.course_sigma())}, {"nis", e.nis}, {"gated", e.gated},
    {"restarted", e.restarted}};
  if (crs != nullptr)
  {
    crs->add_json(j, g);
  }
  return j;
}

// The extra columns of a table with --crs: the coordinates in the CRS and the height above the geoid.
std::string crs_header(const CrsOutput* crs)
{
  if (crs == nullptr || !crs->active())
  {
    return {};
  }
  std::string out;
  if (crs->crs() != nullptr)
  {
    for (const CrsAxis& a : crs->crs()->axes())
    {
      out += fmt::format(" {:>16}", a.abbreviation);
    }
    if (crs->crs()->axes().size() == 2)
    {
      out += fmt::format(" {:>16}", "h");
    }
  }
  return out + fmt::format(" {:>11}", "H geoid (m)");
}

std::string crs_columns(const CrsOutput* crs, const Geodetic& g)
{
  if (crs == nullptr || !crs->active())
  {
    return {};
  }
  std::string out;
  if (crs->crs() != nullptr)
  {
    const Vector3 xyz = crs->crs()->from_wgs84(g);
    const std::vector<CrsAxis>& axes = crs->crs()->axes();
    for (Eigen::Index i = 0; i < 3; ++i)
    {
      const bool angle = static_cast<std::size_t>(i) < axes.size() &&
                         axes[static_cast<std::size_t>(i)].unit.find("degree") != std::string::npos;
      out += fmt::format(" {:>16.{}f}", xyz[i], angle ? 10 : 4);
    }
  }
  return out + fmt::format(" {:>11.4f}", g.h - crs->geoid().separation(g.lat, g.lon));
}

std::string crs_title(const CrsOutput* crs)
{
  if (crs == nullptr || !crs->active())
  {
    return {};
  }
  return fmt::format("{}heights H above the geoid {}\n", crs->crs() != nullptr ? crs->crs_line() + "; " : std::string(),
    crs->geoid().name());
}

} // namespace

void print_track(const storage::Project& project, const storage::SessionInfo& session, const std::string& name,
  bool raw, bool json, const CrsOutput* crs)
{
  std::vector<Sighting> shots;
  std::vector<SensorModel> models;
  bool calibrated = false;
  for (const storage::TargetRow& r : project.targets(session.name, raw))
  {
    if (r.name == name)
    {
      shots.push_back({r.shot.corrected, SightingKind::target, r.name, 0});
      models.push_back(r.shot.model);
      calibrated = calibrated || r.calibrated;
    }
  }
  if (shots.empty())
  {
    throw Error(fmt::format("{}: no target named '{}' in session '{}'", project.file().string(), name, session.name));
  }
  const LocalFrame frame(session.origin);
  const Track track = track_target(shots, models, frame);
  if (json)
  {
    auto filtered = nlohmann::ordered_json::array();
    auto smoothed = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < track.filtered.size(); ++i)
    {
      filtered.push_back(epoch_json(track.filtered[i], frame, crs));
      smoothed.push_back(epoch_json(track.smoothed[i], frame, crs));
    }
    print_json({{"name", name}, {"session", session.name}, {"calibrated", calibrated},
      {"shots", track.filtered.size()}, {"gated", track.gated}, {"filtered", filtered}, {"smoothed", smoothed}});
    return;
  }
  std::string text = fmt::format("track of '{}' in session '{}' ({} shots, {} gated, {}; smoothed)\n", name,
    session.name, track.filtered.size(), track.gated, calibrated ? "calibrated" : "not calibrated");
  text += fmt::format("{:<24} {:>15} {:>15} {:>9} {:>7} {:>12} {:>7} {:>14} {:>5}\n", "time", "lat (deg)", "lon (deg)",
    "h (m)", "sd (m)", "speed (m/s)", "+-", "course (deg)", "+-");
  for (std::size_t i = 0; i < track.smoothed.size(); ++i)
  {
    const TrackEpoch& e = track.smoothed[i];
    const Geodetic g = frame.geodetic(e.position_enu());
    const double sd = std::sqrt(e.covariance(0, 0) + e.covariance(1, 1));
    text += fmt::format("{:<24} {:>15.9f} {:>15.9f} {:>9.3f} {:>7.2f} {:>12.2f} {:>7.2f} {:>14.1f} {:>5.1f}{}\n",
      format_time_iso8601(e.time), g.lat, g.lon, g.h, sd, e.speed(), e.speed_sigma(), e.course(), e.course_sigma(),
      track.filtered[i].gated ? "  gated" : "");
  }
  std::cout << text;
}

nlohmann::ordered_json targets_json(std::span<const storage::TargetRow> rows, const CrsOutput* crs)
{
  // Each shot's part in its named target's estimate.
  const std::vector<storage::NamedTarget> named = storage::name_targets(rows);
  std::vector<const ShotOutcome*> outcome(rows.size(), nullptr);
  std::vector<const storage::NamedTarget*> of(rows.size(), nullptr);
  for (const storage::NamedTarget& t : named)
  {
    for (std::size_t k = 0; k < t.rows.size(); ++k)
    {
      outcome[t.rows[k]] = &t.estimate.outcomes[k];
      of[t.rows[k]] = &t;
    }
  }
  auto out = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    nlohmann::ordered_json j = target_json(rows[i]);
    if (crs != nullptr)
    {
      crs->add_json(j, rows[i].position);
    }
    j["station"] = rows[i].station;
    j["observation_id"] = rows[i].observation_id;
    if (outcome[i] == nullptr) // a deleted shot: in no target's estimate
    {
      j["residual_m"] = nullptr;
      j["test"] = nullptr;
      j["flag"] = "deleted";
      out.push_back(std::move(j));
      continue;
    }
    const ShotOutcome& o = *outcome[i];
    const bool alone = of[i]->rows.size() == 1;
    j["residual_m"] = alone ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.residual_enu.norm());
    j["test"] = alone ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.test);
    j["flag"] = o.use == ShotUse::blunder ? "blunder" : o.use == ShotUse::gated ? "gated" : "used";
    out.push_back(std::move(j));
  }
  return out;
}

nlohmann::ordered_json targets_json(std::span<const storage::NamedTarget> targets, const CrsOutput* crs)
{
  auto out = nlohmann::ordered_json::array();
  for (const storage::NamedTarget& t : targets)
  {
    out.push_back(named_target_json(t));
    if (crs != nullptr)
    {
      crs->add_json(out.back(), t.estimate.fix.geodetic);
    }
  }
  return out;
}

namespace
{

std::string targets_table_header(const CrsOutput* crs)
{
  const std::string_view u = symbol(display_units().length);
  return crs_title(crs) + fmt::format("{:<16} {:<12} {:>15} {:>15} {:>11} {:>8} {:>8} {:<7} {:>6} {:>10}{}\n", "name",
                            "session", "lat (deg)", "lon (deg)", fmt::format("h ({})", u), fmt::format("CE90 ({})", u),
                            fmt::format("LE90 ({})", u), "motion", "shots", "calibrated", crs_header(crs));
}

void append_targets_table_rows(std::string& text, std::span<const storage::NamedTarget> targets, const CrsOutput* crs)
{
  for (const storage::NamedTarget& t : targets)
  {
    const TargetEstimate& e = t.estimate;
    const auto fig = [&](double v) { return t.has_figures ? fmt::format("{:.3f}", length_value(v)) : std::string("-"); };
    const std::string shots = e.used == e.shots ? fmt::format("{}", e.shots) : fmt::format("{}/{}", e.used, e.shots);
    text += fmt::format("{:<16} {:<12} {:>15.10f} {:>15.10f} {:>11.4f} {:>8} {:>8} {:<7} {:>6} {:>10}{}\n", escaped(t.name),
      escaped(t.session), e.fix.geodetic.lat, e.fix.geodetic.lon, length_value(e.fix.geodetic.h), fig(e.figures.ce90), fig(e.figures.le90),
      to_string(e.motion), shots, t.calibrated ? "yes" : "no", crs_columns(crs, e.fix.geodetic));
  }
}

// `targets` and `targets --json` a chunk of named targets at a time (Project::for_each_named_chunk):
// the same text as targets_table and print_json(targets_json(...)) of all of them, in bounded memory.
void stream_named_targets(
  const storage::Project& project, const storage::SessionInfo& session, bool raw, bool json, const CrsOutput* crs)
{
  std::string text = json ? std::string("[") : targets_table_header(crs);
  bool first = true;
  const auto flush = [&text](bool force) {
    if (force || text.size() > (std::size_t{1} << 20))
    {
      std::cout.write(text.data(), static_cast<std::streamsize>(text.size()));
      text.clear();
    }
  };
  project.for_each_named_chunk(session.name, raw,
    [&](std::span<const storage::TargetRow>, std::span<const storage::NamedTarget> targets) {
      if (!json)
      {
        append_targets_table_rows(text, targets, crs);
        flush(false);
        return true;
      }
      for (const storage::NamedTarget& t : targets)
      {
        // As print_json writes each element of the array (nlohmann's compact dump).
        text += first ? "" : ",";
        nlohmann::ordered_json j = named_target_json(t);
        if (crs != nullptr)
        {
          crs->add_json(j, t.estimate.fix.geodetic);
        }
        text += j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
        first = false;
        flush(false);
      }
      return true;
    });
  if (json)
  {
    text += "]\n";
  }
  flush(true);
}

} // namespace

std::string targets_table(std::span<const storage::NamedTarget> targets, const CrsOutput* crs)
{
  std::string text = targets_table_header(crs);
  append_targets_table_rows(text, targets, crs);
  return text;
}

void run_targets(const storage::Project& project, const storage::SessionInfo& session, const TargetsOptions& o)
{
  const CrsOutput crs_output(with_session_crs(o.crs, project, session));
  const CrsOutput* crs = crs_output.active() ? &crs_output : nullptr;
  if (!o.track.empty())
  {
    print_track(project, session, o.track, o.raw, o.json, crs);
    return;
  }
  if (!o.shots)
  {
    stream_named_targets(project, session, o.raw, o.json, crs);
    return;
  }
  // --shots lists the deleted shots too, flagged; the named targets leave them out.
  const std::vector<storage::TargetRow> targets = project.targets(session.name, o.raw, true);
  if (o.json)
  {
    print_json(targets_json(targets, crs));
    return;
  }
  std::string text = crs_title(crs) + fmt::format("{:<16} {:<12} {:>15} {:>15} {:>11} {:>8} {:>8} {:>10} {:>11}{}\n",
                                        "name", "session", "lat (deg)", "lon (deg)", "h (m)", "CE90 (m)", "LE90 (m)",
                                        "calibrated", "observation", crs_header(crs));
  for (const storage::TargetRow& t : targets)
  {
    text += fmt::format("{:<16} {:<12} {:>15.10f} {:>15.10f} {:>11.4f} {:>8} {:>8} {:>10} {:>11}{}{}\n", escaped(t.name),
      escaped(t.session), t.position.lat, t.position.lon, t.position.h, figure(t.ce90), figure(t.le90),
      t.calibrated ? "yes" : "no", t.observation_id, crs_columns(crs, t.position), t.deleted ? "  deleted" : "");
  }
  std::cout << text;
}

} // namespace tnav::ops
