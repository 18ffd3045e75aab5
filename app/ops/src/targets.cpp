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
      : "List the session's targets (the latest fix of each name) and reference points");
  add_project_arguments(cmd, o.file, o.session, front);
  cmd.add_flag("--raw", o.raw, "Positions and figures from the raw observations, without calibration");
  cmd.add_flag("--json", o.json,
    "Print a JSON array: name, session, time, lat, lon, h, enu, ce90, le90, sep, calibrated, calibration_id");
  cmd.add_option("--track", o.track,
       "List the track of target NAME: its shots through a constant-velocity Kalman filter and smoother, with speed "
       "and course and their 1-sigma (JSON: filtered and smoothed epochs)")
    ->type_name("NAME");
}

namespace
{

std::string figure(const std::optional<double>& v)
{
  return v ? fmt::format("{:.3f}", *v) : std::string("-");
}

nlohmann::ordered_json epoch_json(const TrackEpoch& e, const LocalFrame& frame)
{
  const Geodetic g = frame.geodetic(e.position_enu());
  const auto number_or_null = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  const Matrix3 p = e.covariance.topLeftCorner<3, 3>();
  return {{"time", format_time_iso8601(e.time)}, {"lat", g.lat}, {"lon", g.lon}, {"h", g.h},
    {"enu", json_array(e.position_enu())}, {"velocity_enu", json_array(e.velocity_enu())},
    {"sigma_enu", json_array(Vector3(std::sqrt(p(0, 0)), std::sqrt(p(1, 1)), std::sqrt(p(2, 2))))},
    {"speed", e.speed()}, {"speed_sigma", e.speed_sigma()}, {"course", number_or_null(e.course())},
    {"course_sigma", number_or_null(e.course_sigma())}, {"nis", e.nis}, {"gated", e.gated},
    {"restarted", e.restarted}};
}

} // namespace

void print_track(const storage::Project& project, const storage::SessionInfo& session, const std::string& name,
  bool raw, bool json)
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
      filtered.push_back(epoch_json(track.filtered[i], frame));
      smoothed.push_back(epoch_json(track.smoothed[i], frame));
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

nlohmann::ordered_json targets_json(std::span<const storage::TargetRow> rows)
{
  auto out = nlohmann::ordered_json::array();
  for (const storage::TargetRow& t : rows)
  {
    out.push_back(target_json(t));
  }
  return out;
}

void run_targets(const storage::Project& project, const storage::SessionInfo& session, const TargetsOptions& o)
{
  if (!o.track.empty())
  {
    print_track(project, session, o.track, o.raw, o.json);
    return;
  }
  const std::vector<storage::TargetRow> targets = project.targets(session.name, o.raw);
  if (o.json)
  {
    print_json(targets_json(targets));
    return;
  }
  std::string text = fmt::format("{:<16} {:<12} {:>15} {:>15} {:>11} {:>8} {:>8} {:>10}\n", "name", "session",
    "lat (deg)", "lon (deg)", "h (m)", "CE90 (m)", "LE90 (m)", "calibrated");
  for (const storage::TargetRow& t : targets)
  {
    text += fmt::format("{:<16} {:<12} {:>15.10f} {:>15.10f} {:>11.4f} {:>8} {:>8} {:>10}\n", escaped(t.name), escaped(t.session),
      t.position.lat, t.position.lon, t.position.h, figure(t.ce90), figure(t.le90), t.calibrated ? "yes" : "no");
  }
  std::cout << text;
}

} // namespace tnav::ops
