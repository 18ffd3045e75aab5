#include "survey_shell.hpp"

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/measure_report.hpp>
#include <tnav/ops/calibrate.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/calibrate.hpp>
#include <tnav/core/calibration.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/storage/export.hpp>
#include <tnav/viz/render.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <span>

namespace tnav::app
{
namespace
{

struct CommandHelp
{
  const char* name;
  const char* syntax;
  const char* what;
};

constexpr CommandHelp kCommands[] = {
  {"observer", "observer [LAT,LON,H [HEADING PITCH [ROLL]]]",
    "show the observer, or set its position (and attitude, degrees)"},
  {"attitude", "attitude HEADING PITCH [ROLL]", "set the observer's attitude (the boresight), degrees"},
  {"reference", "reference NAME LAT,LON,H [SIGMA]", "add a reference point with a known position (sigma: metres)"},
  {"sight", "sight NAME [HEADING PITCH] RANGE", "sight reference point NAME (the observer's attitude if no angles)"},
  {"shoot", "shoot [HEADING PITCH] RANGE [NAME]", "shoot a target (default name T1, T2, ...); stored at once"},
  {"shoot next", "shoot next [NAME]", "the next shot from the stream (--input) is target NAME"},
  {"name", "name NAME", "name the last shot's target"},
  {"rename", "rename OLD NEW", "rename a target"},
  {"measure", "measure A B [--json]", "slant/horizontal range, height difference, azimuth, elevation (as tnav measure)"},
  {"list", "list [--json]", "the session's targets (latest fix of each name) and reference points"},
  {"undo", "undo", "remove the last shot or sighting of this survey from the project"},
  {"uncertainty", "uncertainty [NAME]", "1-sigma, CEP50/CE90, LE90, SEP50/SEP90 of a target (default: the last)"},
  {"calibrate", "calibrate [paper|exact|full] [--estimate LIST] [--json]",
    "calibrate from the reference sightings, print the residual report, recompute the targets"},
  {"uncalibrate", "uncalibrate", "drop the active calibration (the targets go back to raw)"},
  {"snapshot", "snapshot FILE.png [VIEW]", "write a picture (the window as shown; without one: VIEW top|iso|side|observer)"},
  {"export", "export csv|geojson|kml|cot FILE", "export the session's targets"},
  {"status", "status", "the session, its counts, the stream and what the window shows"},
  {"stream", "stream [wait]", "the stream's counts; wait: until it has ended and its shots are stored"},
  {"help", "help", "this list"},
  {"quit", "quit | exit", "leave (every shot is already stored)"},
};

std::vector<std::string> split(const std::string& line)
{
  std::vector<std::string> out;
  std::string word;
  bool quoted = false;
  bool any = false;
  for (const char c : line)
  {
    if (c == '"')
    {
      quoted = !quoted;
      any = true;
    }
    else if (!quoted && (c == ' ' || c == '\t'))
    {
      if (any)
      {
        out.push_back(word);
      }
      word.clear();
      any = false;
    }
    else
    {
      word += c;
      any = true;
    }
  }
  if (quoted)
  {
    throw UsageError("a quote is not closed (expected \"NAME WITH SPACES\")");
  }
  if (any)
  {
    out.push_back(word);
  }
  return out;
}

double number(const std::string& text, std::string_view what)
{
  return parse_number(text, what);
}

bool is_number(const std::string& text)
{
  try
  {
    (void)parse_number(text, "");
    return true;
  }
  catch (const ParseError&)
  {
    return false;
  }
}

/// Takes `--flag` out of `args`; true if it was there.
bool take_flag(std::vector<std::string>& args, std::string_view flag)
{
  const auto it = std::find(args.begin(), args.end(), flag);
  if (it == args.end())
  {
    return false;
  }
  args.erase(it);
  return true;
}

/// Takes `--option VALUE` out of `args`.
std::optional<std::string> take_option(std::vector<std::string>& args, std::string_view option)
{
  const auto it = std::find(args.begin(), args.end(), option);
  if (it == args.end())
  {
    return std::nullopt;
  }
  if (it + 1 == args.end())
  {
    throw UsageError(fmt::format("{} needs a value", option));
  }
  std::string value = *(it + 1);
  args.erase(it, it + 2);
  return value;
}

void expect_args(const std::vector<std::string>& args, std::size_t min, std::size_t max, std::string_view syntax)
{
  if (args.size() - 1 < min || args.size() - 1 > max)
  {
    throw UsageError(fmt::format("'{}' takes {} (expected '{}')", args.front(),
      min == max ? fmt::format("{} argument{}", min, min == 1 ? "" : "s") : fmt::format("{} to {} arguments", min, max),
      syntax));
  }
}

std::string syntax_of(std::string_view name)
{
  for (const CommandHelp& c : kCommands)
  {
    if (name == c.name)
    {
      return c.syntax;
    }
  }
  return std::string(name);
}

double now_seconds()
{
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

} // namespace

SurveyShell::SurveyShell(storage::Project project, std::string session, SensorModel model, std::string stream)
  : project_(std::move(project))
  , session_(std::move(session))
  , model_(model)
  , stream_(std::move(stream))
{
}

std::string SurveyShell::help_text()
{
  std::string text = "commands (angles in degrees, distances in metres, positions LAT,LON,H):\n";
  for (const CommandHelp& c : kCommands)
  {
    text += fmt::format("  {:<58} {}\n", c.syntax, c.what);
  }
  return text;
}

bool SurveyShell::execute(const std::string& line)
{
  ++line_;
  bool go_on = true;
  try
  {
    const std::string text = line.substr(0, line.find('#'));
    const std::vector<std::string> args = split(text);
    if (!args.empty())
    {
      if (args.front() == "quit" || args.front() == "exit")
      {
        go_on = false;
      }
      else
      {
        dispatch(args);
      }
    }
  }
  catch (const std::exception& e)
  {
    std::cout << std::flush;
    std::cerr << "error: " << e.what() << std::endl;
  }
  std::cout << std::flush;
  return go_on;
}

void SurveyShell::dispatch(const std::vector<std::string>& args)
{
  const std::string& c = args.front();
  if (c == "help" || c == "?")
  {
    std::cout << help_text();
  }
  else if (c == "observer")
  {
    cmd_observer(args);
  }
  else if (c == "attitude")
  {
    cmd_attitude(args);
  }
  else if (c == "reference")
  {
    cmd_reference(args);
  }
  else if (c == "sight")
  {
    cmd_shoot(args, SightingKind::reference);
  }
  else if (c == "shoot")
  {
    cmd_shoot(args, SightingKind::target);
  }
  else if (c == "name")
  {
    cmd_name(args);
  }
  else if (c == "rename")
  {
    cmd_rename(args);
  }
  else if (c == "measure")
  {
    cmd_measure(args);
  }
  else if (c == "list")
  {
    cmd_list(args);
  }
  else if (c == "undo")
  {
    expect_args(args, 0, 0, "undo");
    cmd_undo();
  }
  else if (c == "uncertainty")
  {
    cmd_uncertainty(args);
  }
  else if (c == "calibrate")
  {
    cmd_calibrate(args);
  }
  else if (c == "uncalibrate")
  {
    expect_args(args, 0, 0, "uncalibrate");
    cmd_uncalibrate();
  }
  else if (c == "snapshot")
  {
    cmd_snapshot(args);
  }
  else if (c == "export")
  {
    cmd_export(args);
  }
  else if (c == "status")
  {
    expect_args(args, 0, 0, "status");
    cmd_status();
  }
  else if (c == "stream")
  {
    cmd_stream(args);
  }
  else
  {
    std::string names;
    for (const CommandHelp& h : kCommands)
    {
      if (std::string_view(h.name).find(' ') == std::string_view::npos)
      {
        names += (names.empty() ? "" : ", ") + std::string(h.name);
      }
    }
    throw UsageError(fmt::format("'{}' is not a survey command (expected one of: {}; 'help' shows their syntax)", c, names));
  }
}

bool SurveyShell::session_exists() const
{
  const std::vector<storage::SessionInfo> all = project_.sessions();
  return std::any_of(all.begin(), all.end(), [&](const storage::SessionInfo& s) { return s.name == session_; });
}

std::vector<storage::TargetRow> SurveyShell::targets() const
{
  return session_exists() ? project_.targets(session_) : std::vector<storage::TargetRow>{};
}

std::string SurveyShell::next_target_name() const
{
  std::set<std::string> used;
  for (const storage::TargetRow& t : targets())
  {
    used.insert(t.name);
  }
  if (session_exists())
  {
    for (const Sighting& s : project_.observations(session_))
    {
      used.insert(s.name);
    }
    for (const storage::StoredReference& r : project_.references(session_))
    {
      used.insert(r.point.name);
    }
  }
  for (std::size_t n = 1;; ++n)
  {
    std::string name = fmt::format("T{}", n);
    if (!used.contains(name))
    {
      return name;
    }
  }
}

void SurveyShell::cmd_observer(const std::vector<std::string>& args)
{
  expect_args(args, 0, 4, syntax_of("observer"));
  if (args.size() == 1)
  {
    if (!observer_)
    {
      std::cout << "observer: not set (set it with 'observer LAT,LON,H HEADING PITCH'"
                << (stream_.empty() ? "" : ", or wait for a shot from the stream") << ")\n";
      return;
    }
    const ObserverPose& o = *observer_;
    ops::Table(fmt::format("observer ({})", o.from))
      .row("lat", ops::degrees(o.position.lat))
      .row("lon", ops::degrees(o.position.lon))
      .row("h", ops::metres(o.position.h))
      .row("heading pitch roll", fmt::format("{:.6f} {:.6f} {:.6f} deg", o.attitude.heading, o.attitude.pitch,
                                   o.attitude.roll))
      .print();
    return;
  }
  if (args.size() == 3)
  {
    throw UsageError(fmt::format("the attitude needs a heading and a pitch (expected '{}')", syntax_of("observer")));
  }
  ObserverPose pose;
  pose.position = parse_geodetic(args[1], "observer position");
  pose.attitude = observer_ ? observer_->attitude : Attitude{};
  if (args.size() >= 4)
  {
    pose.attitude = {number(args[2], "heading"), number(args[3], "pitch"), args.size() == 5 ? number(args[4], "roll") : 0.0};
  }
  pose.from = "typed";
  Observation check{0, pose.position, pose.attitude, 1};
  validate(check);
  observer_ = pose;
  std::cout << fmt::format("observer at {:.10f},{:.10f},{:.6f}, heading {:.6f} pitch {:.6f} roll {:.6f} deg\n",
    pose.position.lat, pose.position.lon, pose.position.h, pose.attitude.heading, pose.attitude.pitch,
    pose.attitude.roll);
}

void SurveyShell::cmd_attitude(const std::vector<std::string>& args)
{
  expect_args(args, 2, 3, syntax_of("attitude"));
  if (!observer_)
  {
    throw UsageError("set the observer's position first ('observer LAT,LON,H')");
  }
  ObserverPose pose = *observer_;
  pose.attitude = {number(args[1], "heading"), number(args[2], "pitch"), args.size() == 4 ? number(args[3], "roll") : 0.0};
  pose.from = "typed";
  validate(Observation{0, pose.position, pose.attitude, 1});
  observer_ = pose;
  std::cout << fmt::format("attitude heading {:.6f} pitch {:.6f} roll {:.6f} deg\n", pose.attitude.heading,
    pose.attitude.pitch, pose.attitude.roll);
}

void SurveyShell::cmd_reference(const std::vector<std::string>& args)
{
  expect_args(args, 2, 3, syntax_of("reference"));
  ReferencePoint r;
  r.name = args[1];
  r.position = parse_geodetic(args[2], "reference position");
  if (args.size() == 4)
  {
    r.sigma = number(args[3], "sigma");
    if (!(r.sigma >= 0))
    {
      throw UsageError(fmt::format("sigma: {} (expected metres >= 0)", args[3]));
    }
  }
  storage::ImportOptions o;
  o.session = session_;
  o.source = "survey";
  o.references_source = fmt::format("survey:{}", line_);
  o.sensor_model = model_;
  const storage::ImportResult result = project_.import({}, std::span(&r, 1), o);
  dirty_ = true;
  std::cout << fmt::format("reference {} at {:.10f},{:.10f},{:.6f} (sigma {} m){}\n", r.name, r.position.lat,
    r.position.lon, r.position.h, r.sigma, result.references == 0 ? ": already in the session" : " stored");
}

void SurveyShell::cmd_shoot(const std::vector<std::string>& args, SightingKind kind)
{
  if (kind == SightingKind::target && args.size() >= 2 && args[1] == "next")
  {
    expect_args(args, 1, 2, syntax_of("shoot next"));
    if (stream_.empty())
    {
      throw UsageError("there is no stream: 'shoot next' names the next shot of --input SOURCE");
    }
    armed_name_ = args.size() == 3 ? args[2] : next_target_name();
    std::cout << fmt::format("the next shot from the stream will be target {}\n", *armed_name_);
    return;
  }
  // shoot [HEADING PITCH] RANGE [NAME] / sight NAME [HEADING PITCH] RANGE
  std::vector<std::string> rest(args.begin() + 1, args.end());
  std::string name;
  const std::string syntax = syntax_of(args.front());
  if (kind == SightingKind::reference)
  {
    if (rest.empty() || is_number(rest.front()))
    {
      throw UsageError(fmt::format("'sight' needs the reference point's name first (expected '{}')", syntax));
    }
    name = rest.front();
    rest.erase(rest.begin());
  }
  else if (!rest.empty() && !is_number(rest.back()))
  {
    name = rest.back();
    rest.pop_back();
  }
  if (rest.size() != 1 && rest.size() != 3)
  {
    throw UsageError(fmt::format("'{}' takes a range, or a heading, a pitch and a range (expected '{}')", args.front(), syntax));
  }
  if (!observer_)
  {
    throw UsageError("no observer yet: set it with 'observer LAT,LON,H HEADING PITCH'");
  }
  Sighting s;
  s.kind = kind;
  s.name = name.empty() ? next_target_name() : name;
  s.line = line_;
  s.observation.time = now_seconds();
  s.observation.observer = observer_->position;
  s.observation.attitude = observer_->attitude;
  if (rest.size() == 3)
  {
    s.observation.attitude.heading = number(rest[0], "heading");
    s.observation.attitude.pitch = number(rest[1], "pitch");
  }
  s.observation.range = number(rest.back(), "range");
  validate(s.observation);
  store(std::move(s), "survey", "");
}

void SurveyShell::store(Sighting sighting, const std::string& source, const std::string& prefix, const ShotSigma& reported)
{
  storage::ImportOptions o;
  o.session = session_;
  o.source = source;
  o.sensor_model = model_;
  o.reported = std::span(&reported, 1);
  project_.import(std::span(&sighting, 1), {}, o);
  dirty_ = true;
  const std::optional<std::int64_t> id = project_.last_observation_id(session_);
  if (!id)
  {
    throw Error("the shot was stored but cannot be read back");
  }
  shots_.push_back({*id, sighting.name, sighting.kind});
  const Observation& ob = sighting.observation;
  if (sighting.kind == SightingKind::reference)
  {
    bool known = false;
    for (const storage::StoredReference& r : project_.references(session_))
    {
      known = known || r.point.name == sighting.name;
    }
    std::cout << fmt::format("{}sighting of reference {} stored (observation {}): heading {:.6f} pitch {:.6f} deg, "
                             "range {:.3f} m{}\n",
      prefix, sighting.name, *id, ob.attitude.heading, ob.attitude.pitch, ob.range,
      known ? "" : fmt::format("; note: no reference point '{}' yet (add it with 'reference')", sighting.name));
    return;
  }
  const std::vector<storage::TargetRow> rows = project_.targets(session_);
  const auto it = std::find_if(rows.begin(), rows.end(), [&](const storage::TargetRow& t) { return t.observation_id == *id; });
  if (it == rows.end())
  {
    throw Error("the shot was stored but its target cannot be read back");
  }
  std::cout << fmt::format("{}shot {} stored (observation {}): lat {:.10f} lon {:.10f} h {:.6f} m, ENU {}{}{}\n",
    prefix, it->name, *id, it->position.lat, it->position.lon, it->position.h, ops::metres3(it->enu),
    it->ce90 ? fmt::format(", CE90 {:.3f} m", *it->ce90) : std::string(), it->calibrated ? ", calibrated" : "");
}

void SurveyShell::stream_shot(const NmeaShot& shot)
{
  ++stream_shots_;
  Sighting s = shot.sighting;
  if (armed_name_)
  {
    s.name = *armed_name_;
    s.kind = SightingKind::target;
    armed_name_.reset();
  }
  else if (s.name.starts_with(kUnnamedStreamPrefix))
  {
    s.name = next_target_name();
  }
  observer_ = ObserverPose{s.observation.observer, s.observation.attitude,
    fmt::format("stream, shot at {}", format_time_iso8601(s.observation.time))};
  try
  {
    store(std::move(s), stream_, "stream: ", shot.sigma);
  }
  catch (const std::exception& e)
  {
    std::cout << std::flush;
    std::cerr << "stream: error: " << e.what() << std::endl;
  }
  std::cout << std::flush;
}

void SurveyShell::stream_issue(const NmeaIssue& issue)
{
  ++stream_issues_;
  std::cerr << "stream: warning: " << issue.message << std::endl;
}

void SurveyShell::stream_ended(const NmeaCounts& counts)
{
  stream_end_ = counts;
  std::cout << fmt::format("stream: {} ended: {} lines, {} shots, {} bad or rejected lines\n", stream_, counts.lines,
                 counts.shots, counts.bad_checksum + counts.malformed + counts.unknown + counts.rejected)
            << std::flush;
}

void SurveyShell::cmd_name(const std::vector<std::string>& args)
{
  expect_args(args, 1, 1, syntax_of("name"));
  const auto last = std::find_if(shots_.rbegin(), shots_.rend(), [](const Shot& s) { return s.kind == SightingKind::target; });
  if (last == shots_.rend())
  {
    throw UsageError("no target shot in this survey yet (expected 'shoot' first, or 'rename OLD NEW')");
  }
  const std::string old = last->name;
  project_.rename_target(session_, old, args[1]);
  for (Shot& s : shots_)
  {
    if (s.kind == SightingKind::target && s.name == old)
    {
      s.name = args[1];
    }
  }
  dirty_ = true;
  std::cout << fmt::format("target {} is now {}\n", old, args[1]);
}

void SurveyShell::cmd_rename(const std::vector<std::string>& args)
{
  expect_args(args, 2, 2, syntax_of("rename"));
  if (!session_exists() || project_.rename_target(session_, args[1], args[2]) == 0)
  {
    throw UsageError(fmt::format("no target named '{}' in session '{}'", args[1], session_));
  }
  for (Shot& s : shots_)
  {
    if (s.kind == SightingKind::target && s.name == args[1])
    {
      s.name = args[2];
    }
  }
  dirty_ = true;
  std::cout << fmt::format("target {} is now {}\n", args[1], args[2]);
}

void SurveyShell::cmd_measure(const std::vector<std::string>& in)
{
  std::vector<std::string> args = in;
  const bool json = take_flag(args, "--json");
  expect_args(args, 2, 2, syntax_of("measure"));
  const std::vector<storage::TargetRow> rows = targets();
  const ops::LatestTargets latest(rows);
  const std::string where = fmt::format("session '{}'", session_);
  const storage::TargetRow& a = latest.find(args[1], project_.file().string(), where);
  const storage::TargetRow& b = latest.find(args[2], project_.file().string(), where);
  if (json)
  {
    ops::print_json(ops::measure_json(a, b));
    return;
  }
  ops::print_measure(a, b);
}

void SurveyShell::cmd_list(const std::vector<std::string>& in)
{
  std::vector<std::string> args = in;
  const bool json = take_flag(args, "--json");
  expect_args(args, 0, 0, syntax_of("list"));
  const std::vector<storage::TargetRow> rows = targets();
  if (json)
  {
    auto out = nlohmann::ordered_json::array();
    for (const storage::TargetRow& t : rows)
    {
      out.push_back(ops::target_json(t));
    }
    ops::print_json(out);
    return;
  }
  const ops::LatestTargets latest(rows);
  std::map<std::string, std::size_t> fixes;
  for (const storage::TargetRow& t : rows)
  {
    ++fixes[t.name];
  }
  std::cout << fmt::format("session '{}': {} targets ({} shots)\n", session_, latest.order.size(), rows.size());
  if (!latest.order.empty())
  {
    std::cout << fmt::format("  {:<16} {:>16} {:>16} {:>12} {:>9} {:>6}  {}\n", "name", "lat (deg)", "lon (deg)", "h (m)",
      "CE90 (m)", "fixes", "position");
  }
  for (const storage::TargetRow* t : latest.order)
  {
    std::cout << fmt::format("  {:<16} {:>16.10f} {:>16.10f} {:>12.4f} {:>9} {:>6}  {}\n", t->name, t->position.lat,
      t->position.lon, t->position.h, t->ce90 ? fmt::format("{:.3f}", *t->ce90) : std::string("-"), fixes[t->name],
      t->calibrated ? "calibrated" : "raw");
  }
  if (session_exists())
  {
    for (const storage::StoredReference& r : project_.references(session_))
    {
      std::cout << fmt::format("  reference {:<10} {:>16.10f} {:>16.10f} {:>12.4f}  sigma {} m\n", r.point.name,
        r.point.position.lat, r.point.position.lon, r.point.position.h, r.point.sigma);
    }
  }
}

void SurveyShell::cmd_undo()
{
  if (shots_.empty())
  {
    throw UsageError("nothing to undo: no shot or sighting in this survey yet");
  }
  const Shot last = shots_.back();
  if (!project_.remove_observation(last.observation_id))
  {
    shots_.pop_back();
    throw Error(fmt::format("observation {} ({}) is no longer in the project", last.observation_id, last.name));
  }
  shots_.pop_back();
  dirty_ = true;
  std::cout << fmt::format("removed the {} of {} (observation {})\n",
    last.kind == SightingKind::target ? "shot" : "sighting", last.name, last.observation_id);
}

void SurveyShell::cmd_uncertainty(const std::vector<std::string>& args)
{
  expect_args(args, 0, 1, syntax_of("uncertainty"));
  const std::vector<storage::TargetRow> rows = targets();
  if (rows.empty())
  {
    throw UsageError(fmt::format("session '{}' has no targets yet", session_));
  }
  const ops::LatestTargets latest(rows);
  const storage::TargetRow& t =
    args.size() == 2 ? latest.find(args[1], project_.file().string(), fmt::format("session '{}'", session_)) : rows.back();
  // The row's derived shot: the figures `tnav targets` stores and every door prints.
  const Covariance3 c = shot_covariance(t.shot);
  const Accuracy a = accuracy(c);
  const Vector3 sigma(std::sqrt(c(0, 0)), std::sqrt(c(1, 1)), std::sqrt(c(2, 2)));
  ops::Table(fmt::format("uncertainty of {} ({}, {} sensor model)", t.name, t.calibrated ? "calibrated" : "raw",
          "the survey's"))
    .row("1-sigma E N U", ops::metres3(sigma))
    .row("CEP50 / CE90", fmt::format("{:.3f} / {:.3f} m (horizontal)", a.cep50, a.ce90))
    .row("LE90", fmt::format("{:.3f} m (vertical)", a.le90))
    .row("SEP50 / SEP90", fmt::format("{:.3f} / {:.3f} m", a.sep50, a.sep90))
    .print();
}

void SurveyShell::cmd_calibrate(const std::vector<std::string>& in)
{
  std::vector<std::string> args = in;
  const bool json = take_flag(args, "--json");
  const std::optional<std::string> estimate = take_option(args, "--estimate");
  expect_args(args, 0, 1, syntax_of("calibrate"));
  const CalibrationMethod method = parse_calibration_method(args.size() == 2 ? args[1] : "full", "method");
  const Unknowns unknowns = Unknowns::parse(estimate.value_or(""), "--estimate");
  if (!session_exists())
  {
    throw UsageError(fmt::format("session '{}' has no sightings yet (expected 'reference' and 'sight' first)", session_));
  }
  const ops::SessionCalibration c = ops::calibrate_session(project_, session_, method, unknowns, model_);
  dirty_ = true;
  if (json)
  {
    ops::print_json(ops::calibration_json(c, session_));
    return;
  }
  ops::print_report(c.result);
  std::cout << fmt::format("stored as calibration {} of session '{}'; its targets were recomputed\n", c.id, session_);
}

void SurveyShell::cmd_uncalibrate()
{
  if (!session_exists() || !project_.active_calibration(session_))
  {
    throw UsageError(fmt::format("session '{}' has no active calibration", session_));
  }
  project_.remove_calibration(session_);
  dirty_ = true;
  std::cout << fmt::format("session '{}' is uncalibrated; its targets were recomputed from the raw observations\n",
    session_);
}

ops::LoadedScene SurveyShell::scene() const
{
  return ops::scene_of_session(project_, session_, false, true);
}

void SurveyShell::cmd_snapshot(const std::vector<std::string>& args)
{
  expect_args(args, 1, 2, syntax_of("snapshot"));
  const std::filesystem::path png(args[1]);
  if (window_ != nullptr)
  {
    if (args.size() == 3)
    {
      throw UsageError("the snapshot is the window as shown (press 1-4 in it for the view); VIEW goes without a window");
    }
    refresh_window();
    window_->screenshot(png);
    std::cout << fmt::format("wrote {} (the window, {} targets)\n", png.string(), window_->shown_targets());
    return;
  }
  viz::SnapshotOptions options;
  if (args.size() == 3)
  {
    options.scene.view = viz::parse_view_preset(args[2], "view");
  }
  const ops::LoadedScene loaded = scene();
  (void)viz::write_snapshot(loaded.scene, options, png);
  std::cout << fmt::format("wrote {} ({}x{}, {} targets)\n", png.string(), options.size.width, options.size.height,
    loaded.scene.targets.size());
}

void SurveyShell::cmd_export(const std::vector<std::string>& args)
{
  expect_args(args, 2, 2, syntax_of("export"));
  const auto format = storage::export_format(args[1]);
  if (!format)
  {
    throw UsageError(fmt::format("'{}' is not a format (expected csv, geojson, kml or cot)", args[1]));
  }
  const std::vector<storage::TargetRow> rows = targets();
  const std::filesystem::path out(args[2]);
  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream stream(tmp, std::ios::binary | std::ios::trunc);
    if (!stream)
    {
      throw Error(fmt::format("{}: cannot open the file for writing", out.string()));
    }
    storage::write(stream, *format, rows);
    stream.flush();
    if (!stream)
    {
      stream.close();
      std::filesystem::remove(tmp);
      throw Error(fmt::format("{}: writing failed (disk full?)", out.string()));
    }
  }
  std::filesystem::rename(tmp, out);
  std::cout << fmt::format("wrote {} targets to {} ({})\n", rows.size(), out.string(), args[1]);
}

void SurveyShell::cmd_status()
{
  std::int64_t observations = 0;
  std::int64_t target_count = 0;
  std::int64_t references = 0;
  std::string calibration = "none";
  for (const storage::SessionInfo& s : project_.sessions())
  {
    if (s.name == session_)
    {
      observations = s.observations;
      target_count = s.targets;
      references = s.references;
      calibration = s.calibration.value_or("none");
    }
  }
  std::cout << fmt::format("session: {} in {}\n", session_, project_.file().string());
  std::cout << fmt::format("stored: {} observations, {} target shots, {} reference points; calibration: {}\n",
    observations, target_count, references, calibration);
  std::cout << fmt::format("this survey: {} shots and sightings (undo removes the last)\n", shots_.size());
  if (stream_.empty())
  {
    std::cout << "stream: none\n";
  }
  else
  {
    std::cout << fmt::format("stream: {} ({}; {} shots, {} issues)\n", stream_, stream_end_ ? "ended" : "live",
      stream_shots_, stream_issues_);
  }
  if (window_ != nullptr)
  {
    refresh_window();
    std::cout << fmt::format("window: {} targets shown\n", window_->shown_targets());
  }
  else
  {
    std::cout << "window: none\n";
  }
}

void SurveyShell::cmd_stream(const std::vector<std::string>& args)
{
  expect_args(args, 0, 1, syntax_of("stream"));
  if (args.size() == 2 && args[1] != "wait")
  {
    throw UsageError(fmt::format("'stream {}' (expected 'stream' or 'stream wait')", args[1]));
  }
  if (stream_.empty())
  {
    throw UsageError("there is no stream (expected 'tnav survey FILE --input SOURCE')");
  }
  std::cout << fmt::format("stream: {} ({}): {} shots stored or refused, {} issues", stream_,
    stream_end_ ? "ended" : "live", stream_shots_, stream_issues_);
  if (stream_end_)
  {
    std::cout << fmt::format("; {} lines, {} sentences", stream_end_->lines, stream_end_->sentences);
  }
  std::cout << '\n';
}

void SurveyShell::set_window(SurveyWindow* window)
{
  window_ = window;
  dirty_ = true;
}

void SurveyShell::refresh_window()
{
  if (window_ == nullptr || !dirty_)
  {
    return;
  }
  dirty_ = false;
  try
  {
    window_->show(scene());
  }
  catch (const std::exception& e)
  {
    std::cerr << "window: error: " << e.what() << std::endl;
  }
}

} // namespace tnav::app
