// The survey shell's own commands: the observer's pose, reference points, shots and sightings
// (stored at once, one transaction each), naming the last shot, undo and a target's uncertainty;
// and the shots of the device stream. Every command is a CLI11 definition (survey_shell.hpp).

#include "survey_shell.hpp"

#include <tnav/ops/crs_output.hpp>
#include <tnav/ops/measure_report.hpp>
#include <tnav/ops/output.hpp>

#include <tnav/core/io/csv.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/shot.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <span>

namespace tnav::app
{
namespace
{

/// A length or an angle (a number, with or without a unit, or DMS), not a name.
bool is_number(const std::string& text)
{
  for (const auto& parse : {parse_length, parse_angle})
  {
    try
    {
      (void)parse(text, "");
      return true;
    }
    catch (const ParseError&)
    {
    }
  }
  return false;
}

double now_seconds()
{
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// The words of `shoot` and `sight`, and of the observer's pose.
struct ShotWords
{
  std::string name;
  std::vector<std::string> words;
};

struct ReferenceWords
{
  std::string name;
  std::string position;
  std::string sigma;
  std::string crs;
  bool strict = false;
};

struct PoseWords
{
  std::string position;
  std::string heading;
  std::string pitch;
  std::string roll;
};

Attitude attitude_of(const PoseWords& w)
{
  return {parse_angle(w.heading, "heading"), parse_angle(w.pitch, "pitch"),
    w.roll.empty() ? 0.0 : parse_angle(w.roll, "roll")};
}

/// HEADING PITCH [ROLL] as positionals: the heading and the pitch go together.
void add_attitude(CLI::App& app, PoseWords& w, bool required)
{
  CLI::Option* heading = app.add_option("HEADING", w.heading,
    "Boresight azimuth, clockwise from true north (degrees; also 30:15:00 or 538mil)");
  CLI::Option* pitch = app.add_option("PITCH", w.pitch,
    "The laser's vertical angle: the boresight's elevation above the horizontal (degrees, not the zenith distance; "
    "also DMS or mils)");
  app.add_option("ROLL", w.roll, "Roll (degrees, default 0)");
  if (required)
  {
    heading->required();
    pitch->required();
  }
  else
  {
    heading->needs(pitch);
    pitch->needs(heading);
  }
}

} // namespace

std::vector<SurveyShell::Command> SurveyShell::shot_commands(SurveyShell* shell)
{
  std::vector<Command> table;
  table.push_back({"observer", {}, [shell](CLI::App& app) {
                     auto w = std::make_shared<PoseWords>();
                     app.description("Show the observer, or set its position (and attitude)");
                     app.add_option("POSITION", w->position, "The observer's position")->type_name("LAT,LON,H");
                     add_attitude(app, *w, false);
                     app.callback([shell, w] {
                       if (w->position.empty())
                       {
                         shell->show_observer();
                         return;
                       }
                       ObserverPose pose;
                       pose.position = parse_geodetic(w->position, "observer position");
                       pose.attitude = shell->observer_ ? shell->observer_->attitude : Attitude{};
                       if (!w->heading.empty())
                       {
                         pose.attitude = attitude_of(*w);
                       }
                       shell->set_observer(pose);
                     });
                   }});
  table.push_back({"attitude", {}, [shell](CLI::App& app) {
                     auto w = std::make_shared<PoseWords>();
                     app.description("Set the observer's attitude (the boresight)");
                     add_attitude(app, *w, true);
                     app.callback([shell, w] {
                       if (!shell->observer_)
                       {
                         throw UsageError("set the observer's position first ('observer LAT,LON,H')");
                       }
                       ObserverPose pose = *shell->observer_;
                       pose.attitude = attitude_of(*w);
                       shell->set_observer(pose, "attitude");
                     });
                   }});
  table.push_back({"reference", {}, [shell](CLI::App& app) {
                     auto r = std::make_shared<ReferenceWords>();
                     app.description("Add a reference point with a known position");
                     app.add_option("NAME", r->name, "The reference point's name")->required();
                     app.add_option("POSITION", r->position, "Its known position (X,Y,Z with --crs)")
                       ->type_name("LAT,LON,H")
                       ->required();
                     app.add_option("SIGMA", r->sigma, "The 1-sigma of its position (metres, default 0.05)");
                     app.add_option("--crs", r->crs,
                          "POSITION is X,Y,Z in this CRS (any PROJ string: EPSG:32652+5773), in its own axis order "
                          "and units")
                       ->type_name("CODE");
                     app.add_flag("--strict-crs", r->strict,
                       "Refuse a CRS that PROJ can reach from WGS84 only by an inexact (ballpark) transformation, "
                       "instead of warning");
                     app.callback([shell, r] { shell->add_reference(r->name, r->position, r->sigma, r->crs, r->strict); });
                   }});
  table.push_back({"sight", {}, [shell](CLI::App& app) {
                     auto w = std::make_shared<ShotWords>();
                     app.description("Sight reference point NAME (along the observer's attitude when no angles are "
                                     "given)");
                     app.add_option("NAME", w->name, "The reference point")->required();
                     app.add_option("WORDS", w->words, "A range along the observer's attitude, or typed angles")
                       ->type_name("[HEADING PITCH] RANGE");
                     app.callback([shell, w] { shell->shoot(SightingKind::reference, w->name, w->words); });
                   }});
  table.push_back({"shoot", {}, [shell](CLI::App& app) {
                     auto w = std::make_shared<ShotWords>();
                     auto armed = std::make_shared<std::string>();
                     app.description("Shoot a target: a range along the observer's attitude, or typed angles "
                                     "(default names T1, T2, ...); stored at once");
                     app.add_option("WORDS", w->words, "The angles and range, then the target's name")
                       ->type_name("[HEADING PITCH] RANGE [NAME]");
                     auto moving = std::make_shared<bool>(false);
                     auto still = std::make_shared<bool>(false);
                     app.add_flag("--moving", *moving, "The target moves: its shots are a track (else decided from them)");
                     app.add_flag("--static", *still,
                       "The target stands still: its shots are adjusted as one point (else decided from them)");
                     CLI::App* next = app.add_subcommand("next", "The next shot from the stream (--input) is target NAME");
                     next->add_option("NAME", *armed, "The target's name (default: the next T1, T2, ...)");
                     app.callback([shell, w, armed, next, moving, still] {
                       if (*moving && *still)
                       {
                         throw UsageError("--moving and --static contradict each other (expected one of them)");
                       }
                       if (next->parsed())
                       {
                         shell->arm(*armed);
                         return;
                       }
                       std::optional<Motion> motion;
                       if (*moving || *still)
                       {
                         motion = *moving ? Motion::moving : Motion::static_target;
                       }
                       shell->shoot(SightingKind::target, "", w->words, motion);
                     });
                   }});
  table.push_back({"name", {}, [shell](CLI::App& app) {
                     auto name = std::make_shared<std::string>();
                     app.description("Name the last shot's target");
                     app.add_option("NAME", *name, "Its name")->required();
                     app.callback([shell, name] { shell->name_last(*name); });
                   }});
  table.push_back({"undo", {}, [shell](CLI::App& app) {
                     app.description("Remove the last shot or sighting of this survey from the project");
                     app.callback([shell] { shell->undo(); });
                   }});
  table.push_back({"uncertainty", {}, [shell](CLI::App& app) {
                     auto name = std::make_shared<std::string>();
                     app.description("1-sigma E N U, CEP50/CE90, LE90, SEP50/SEP90 of a target");
                     app.add_option("NAME", *name, "The target (default: the last shot)");
                     app.callback([shell, name] { shell->cmd_uncertainty(*name); });
                   }});
  return table;
}

void SurveyShell::show_observer() const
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
    .row("heading", ops::angle(o.attitude.heading))
    .row("pitch (vertical angle)", ops::angle(o.attitude.pitch))
    .row("roll", ops::angle(o.attitude.roll))
    .print();
}

void SurveyShell::set_observer(ObserverPose pose, std::string_view what)
{
  pose.from = "typed";
  validate(Observation{0, pose.position, pose.attitude, 1});
  observer_ = pose;
  if (what == "attitude")
  {
    std::cout << fmt::format("attitude heading {:.6f} pitch {:.6f} roll {:.6f} deg\n", pose.attitude.heading,
      pose.attitude.pitch, pose.attitude.roll);
    return;
  }
  std::cout << fmt::format("observer at {:.10f},{:.10f},{:.6f}, heading {:.6f} pitch {:.6f} roll {:.6f} deg\n",
    pose.position.lat, pose.position.lon, pose.position.h, pose.attitude.heading, pose.attitude.pitch,
    pose.attitude.roll);
}

void SurveyShell::add_reference(const std::string& name, const std::string& position, const std::string& sigma,
  const std::string& crs, bool strict)
{
  ReferencePoint r;
  r.name = name;
  std::string given;
  if (crs.empty())
  {
    r.position = parse_geodetic(position, "reference position");
  }
  else
  {
    // As --references-crs takes a reference point CSV's x, y, z (ops crs_output.hpp).
    const Crs c = ops::input_crs(crs, strict, "--crs");
    r.position = ops::parse_crs_point(position, c, "reference position");
    given = fmt::format(" (given as {} in {}: {})", position, c.label(), c.axis_order());
  }
  if (!sigma.empty())
  {
    r.sigma = parse_length(sigma, "sigma");
    if (!(r.sigma >= 0))
    {
      throw UsageError(fmt::format("sigma: {} (expected metres >= 0)", sigma));
    }
  }
  storage::ImportOptions o;
  o.session = session_;
  o.source = "survey";
  o.references_source = fmt::format("survey:{}", line_);
  o.sensor_model = model_;
  const storage::ImportResult result = project_.import({}, std::span(&r, 1), o);
  changed();
  note_name(r.name);
  std::cout << fmt::format("reference {} at {:.10f},{:.10f},{:.6f}{} (sigma {} m){}\n", r.name, r.position.lat,
    r.position.lon, r.position.h, given, r.sigma, result.references == 0 ? ": already in the session" : " stored");
}

void SurveyShell::arm(const std::string& name)
{
  if (stream_.empty())
  {
    throw UsageError("there is no stream: 'shoot next' names the next shot of --input SOURCE");
  }
  armed_name_ = name.empty() ? next_target_name() : name;
  std::cout << fmt::format("the next shot from the stream will be target {}\n", *armed_name_);
}

void SurveyShell::shoot(SightingKind kind, std::string name, std::vector<std::string> rest, std::optional<Motion> motion)
{
  // shoot [HEADING PITCH] RANGE [NAME] / sight NAME [HEADING PITCH] RANGE
  const char* command = kind == SightingKind::reference ? "sight" : "shoot";
  const char* syntax =
    kind == SightingKind::reference ? "sight NAME [HEADING PITCH] RANGE" : "shoot [HEADING PITCH] RANGE [NAME]";
  if (kind == SightingKind::reference && is_number(name))
  {
    throw UsageError(fmt::format("'sight' needs the reference point's name first (expected '{}')", syntax));
  }
  if (kind == SightingKind::target && !rest.empty() && !is_number(rest.back()))
  {
    name = rest.back();
    rest.pop_back();
  }
  if (rest.size() != 1 && rest.size() != 3)
  {
    throw UsageError(
      fmt::format("'{}' takes a range, or a heading, a pitch and a range (expected '{}')", command, syntax));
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
    s.observation.attitude.heading = parse_angle(rest[0], "heading");
    s.observation.attitude.pitch = parse_angle(rest[1], "pitch");
  }
  s.observation.range = parse_length(rest.back(), "range");
  s.motion = motion;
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
  changed();
  note_name(sighting.name);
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
  // That one row, not the session's: a shot costs the same in a session of any size.
  const std::optional<storage::TargetRow> t = project_.target(*id);
  if (!t)
  {
    throw Error("the shot was stored but its target cannot be read back");
  }
  std::cout << fmt::format("{}shot {} stored (observation {}): lat {:.10f} lon {:.10f} h {:.6f} m, ENU {}{}{}\n",
    prefix, t->name, *id, t->position.lat, t->position.lon, t->position.h, ops::metres3(t->enu),
    t->ce90 ? fmt::format(", CE90 {:.3f} m", *t->ce90) : std::string(), t->calibrated ? ", calibrated" : "");
}

std::string SurveyShell::next_target_name()
{
  if (!used_names_)
  {
    // Once per run: every name the session uses now (its targets' current names, the names its
    // raw observations were shot under, its reference points); this shell adds its own after.
    used_names_.emplace();
    if (session_exists())
    {
      // Deleted shots keep their names: a restore brings them back.
      for (const storage::TargetRow& t : project_.targets(session_, false, true))
      {
        used_names_->insert(t.name);
      }
      for (const Sighting& s : project_.observations(session_, true))
      {
        used_names_->insert(s.name);
      }
      for (const storage::StoredReference& r : project_.references(session_))
      {
        used_names_->insert(r.point.name);
      }
    }
  }
  for (;; ++next_number_)
  {
    std::string name = fmt::format("T{}", next_number_);
    if (!used_names_->contains(name))
    {
      return name;
    }
  }
}

void SurveyShell::note_name(const std::string& name)
{
  if (used_names_)
  {
    used_names_->insert(name);
  }
}

void SurveyShell::renamed(const std::string& from, const std::string& to)
{
  for (ops::StoredShot& s : shots_)
  {
    if (s.kind == SightingKind::target && s.name == from)
    {
      s.name = to;
    }
  }
  note_name(to);
  changed();
}

void SurveyShell::stream_shot(const NmeaShot& shot)
{
  ++stream_shots_;
  Sighting s = shot.sighting;
  try
  {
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
    store(std::move(s), stream_, "stream: ", shot.sigma);
    ++stream_stored_;
  }
  catch (const std::exception& e)
  {
    std::cout << std::flush;
    std::cerr << "stream: error: " << e.what() << std::endl;
  }
  publish_cot();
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

void SurveyShell::name_last(const std::string& name)
{
  const auto last =
    std::find_if(shots_.rbegin(), shots_.rend(), [](const ops::StoredShot& s) { return s.kind == SightingKind::target; });
  if (last == shots_.rend())
  {
    throw UsageError("no target shot in this survey yet (expected 'shoot' first, or 'rename OLD NEW')");
  }
  const std::string old = last->name;
  (void)ops::rename_target(project_, session_, old, name);
  renamed(old, name);
  std::cout << fmt::format("target {} is now {}\n", old, name);
}

void SurveyShell::undo()
{
  if (shots_.empty())
  {
    throw UsageError("nothing to undo: no shot or sighting in this survey yet");
  }
  const ops::StoredShot last = shots_.back();
  shots_.pop_back();
  changed();
  ops::remove_shot(project_, last);
}

void SurveyShell::cmd_uncertainty(const std::string& name)
{
  const std::vector<storage::TargetRow> rows = targets();
  if (rows.empty())
  {
    throw UsageError(fmt::format("session '{}' has no targets yet", session_));
  }
  const ops::LatestTargets latest(rows);
  const storage::TargetRow& t = latest.find(
    name.empty() ? rows.back().name : name, project_.file().string(), fmt::format("session '{}'", session_));
  // The named target's estimate (storage name_targets): the figures `tnav targets` lists and every
  // door prints.
  Covariance3 c = Covariance3::Zero();
  Geodetic position = t.position;
  for (const storage::NamedTarget& n : storage::name_targets(rows))
  {
    if (n.name == t.name)
    {
      c = n.estimate.covariance;
      position = n.estimate.fix.geodetic;
    }
  }
  const Accuracy a = accuracy(c);
  const Vector3 sigma(std::sqrt(c(0, 0)), std::sqrt(c(1, 1)), std::sqrt(c(2, 2)));
  ops::Table table(fmt::format("uncertainty of {} ({}, {} sensor model)", t.name, t.calibrated ? "calibrated" : "raw",
    "the survey's"));
  table.row("lat lon h", fmt::format("{:.10f} {:.10f} {:.4f}", position.lat, position.lon, position.h));
  // In the session's one CRS (the project's, else the UTM zone of its origin), as `list` shows it.
  const ops::CrsOutput crs(ops::with_session_crs({}, project_, project_.session(session_)));
  crs.add_rows(table, position);
  table.row("1-sigma E N U", ops::metres3(sigma))
    .row("CEP50 / CE90", fmt::format("{:.3f} / {:.3f} m (horizontal)", a.cep50, a.ce90))
    .row("LE90", fmt::format("{:.3f} m (vertical)", a.le90))
    .row("SEP50 / SEP90", fmt::format("{:.3f} / {:.3f} m", a.sep50, a.sep90))
    .print();
}

} // namespace tnav::app
