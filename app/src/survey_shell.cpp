// The survey shell's command table, parsing and help, and the commands it shares with the
// subcommands (each built by the subcommand's own definition, tnav/ops/command.hpp).

#include "survey_shell.hpp"

#include "net_source.hpp"

#include <tnav/ops/calibrate.hpp>
#include <tnav/ops/command.hpp>
#include <tnav/ops/export.hpp>
#include <tnav/ops/measure.hpp>
#include <tnav/ops/measure_report.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/core/command_line.hpp>
#include <tnav/core/error.hpp>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <utility>

namespace tnav::app
{

namespace
{

std::string iso_date(std::chrono::year_month_day d)
{
  return fmt::format("{:04}-{:02}-{:02}", static_cast<int>(d.year()), static_cast<unsigned>(d.month()),
    static_cast<unsigned>(d.day()));
}

} // namespace

void StreamLink::give_date(std::chrono::year_month_day date)
{
  const std::lock_guard lock(mutex_);
  date_ = date;
}

std::optional<std::chrono::year_month_day> StreamLink::take_date()
{
  const std::lock_guard lock(mutex_);
  return std::exchange(date_, std::nullopt);
}

void StreamLink::publish(const NmeaReader& reader)
{
  NmeaHealth now = reader.health();
  const auto at = std::chrono::steady_clock::now();
  const std::lock_guard lock(mutex_);
  if (now.fixes > health_.reader.fixes)
  {
    health_.fix_read_at = at;
  }
  if (now.attitude_samples > health_.reader.attitude_samples)
  {
    health_.attitude_read_at = at;
  }
  health_.reader = now;
  health_.counts = reader.counts();
}

StreamLink::Health StreamLink::health() const
{
  const std::lock_guard lock(mutex_);
  return health_;
}

SurveyShell::SurveyShell(storage::Project project, std::string session, SensorModel model, std::string stream)
  : project_(std::move(project))
  , session_(std::move(session))
  , model_(model)
  , stream_(std::move(stream))
{
}

std::vector<SurveyShell::Command> SurveyShell::commands(SurveyShell* shell)
{
  std::vector<Command> table = shot_commands(shell);
  const auto front = ops::Front::shell;
  table.push_back({"rename", {}, [shell, front](CLI::App& app) {
                     auto o = std::make_shared<ops::RenameOptions>();
                     ops::define_rename(app, *o, front);
                     app.callback([shell, o] {
                       ops::run_rename(shell->project_, shell->session_, *o);
                       shell->renamed(o->from, o->to);
                     });
                   }});
  for (const bool restore : {false, true})
  {
    table.push_back({restore ? "restore" : "delete", {}, [shell, front, restore](CLI::App& app) {
                       auto o = std::make_shared<ops::DeleteOptions>();
                       ops::define_delete(app, *o, front, restore);
                       app.callback([shell, o, restore] {
                         shell->changed();
                         ops::run_delete(shell->project_, shell->session_, *o, restore);
                       });
                     }});
  }
  table.push_back({"measure", {}, [shell, front](CLI::App& app) {
                     auto o = std::make_shared<ops::MeasureOptions>();
                     ops::define_measure(app, *o, front);
                     app.callback([shell, o] {
                       shell->require_session("targets to measure");
                       ops::run_measure(shell->project_, shell->session_, *o);
                     });
                   }});
  table.push_back({"list", {"targets"}, [shell, front](CLI::App& app) {
                     auto o = std::make_shared<ops::TargetsOptions>();
                     ops::define_targets(app, *o, front);
                     app.callback([shell, o] { shell->cmd_list(*o); });
                   }});
  table.push_back({"calibrate", {}, [shell, front](CLI::App& app) {
                     auto o = std::make_shared<ops::CalibrateOptions>();
                     ops::define_calibrate(app, *o, front);
                     app.callback([shell, o] {
                       (void)ops::calibration_method(*o); // the options' errors first
                       (void)ops::calibration_unknowns(*o);
                       if (!shell->session_exists())
                       {
                         throw UsageError(fmt::format("session '{}' has no sightings yet (expected 'reference' and "
                                                      "'sight' first)",
                           shell->session_));
                       }
                       shell->changed();
                       ops::run_calibrate(shell->project_, shell->session_, *o);
                     });
                   }});
  table.push_back({"uncalibrate", {}, [shell](CLI::App& app) {
                     app.description("Drop the active calibration (the targets go back to raw)");
                     app.callback([shell] { shell->cmd_uncalibrate(); });
                   }});
  table.push_back({"snapshot", {}, [shell, front](CLI::App& app) {
                     auto o = std::make_shared<ops::SnapshotCommandOptions>();
                     ops::define_snapshot(app, *o, front);
                     app.footer("With the window open, the picture is the window as shown (press 1-4 in it for the "
                                "view), and no option but the file goes with it.");
                     app.callback([shell, o] { shell->cmd_snapshot(*o); });
                   }});
  table.push_back({"export", {}, [shell, front](CLI::App& app) {
                     auto o = std::make_shared<ops::ExportOptions>();
                     ops::define_export(app, *o, front);
                     app.callback([shell, o] {
                       shell->require_session("targets to export");
                       ops::run_export(shell->project_, shell->session_, *o);
                     });
                   }});
  table.push_back({"status", {}, [shell](CLI::App& app) {
                     app.description("The session, its counts, the stream and its health, and what the window shows");
                     app.callback([shell] { shell->cmd_status(); });
                   }});
  table.push_back({"stream", {}, [shell](CLI::App& app) {
                     app.description("The stream's counts");
                     app.add_subcommand("wait", "Wait until the stream has ended and its shots are stored, then its "
                                                "counts");
                     app.callback([shell] { shell->cmd_stream(); });
                   }});
  table.push_back({"date", {}, [shell](CLI::App& app) {
                     auto text = std::make_shared<std::string>();
                     app.description("Give the stream the UTC date of its first day, for a log without RMC (an RMC's "
                                     "date wins once it comes)");
                     app.add_option("DATE", *text, "The UTC date")->type_name("YYYY-MM-DD")->required();
                     app.callback([shell, text] { shell->cmd_date(*text); });
                   }});
  table.push_back({"help", {"?"}, [shell](CLI::App& app) {
                     auto name = std::make_shared<std::string>();
                     app.description("This list, or the options of one command (as COMMAND --help)");
                     app.add_option("COMMAND", *name, "The command");
                     app.callback([shell, name] {
                       if (name->empty())
                       {
                         std::cout << help_text();
                         return;
                       }
                       shell->dispatch({*name, "--help"});
                     });
                   }});
  table.push_back({"quit", {"exit"}, [shell](CLI::App& app) {
                     app.description("Leave; every shot is already stored (the end of input leaves too)");
                     app.callback([shell] { shell->quit_ = true; });
                   }});
  return table;
}

std::string SurveyShell::help_text()
{
  std::string text = "commands (angles in degrees, distances in metres, positions LAT,LON,H;\n"
                     "'help COMMAND' or 'COMMAND --help' lists a command's options):\n";
  const auto line = [&text](const std::string& syntax, const std::string& what) {
    constexpr std::size_t kColumn = 44;
    text += syntax.size() < kColumn ? fmt::format("  {:<{}} {}\n", syntax, kColumn, what)
                                    : fmt::format("  {}\n  {:<{}} {}\n", syntax, "", kColumn, what);
  };
  for (const Command& c : commands(nullptr))
  {
    CLI::App app(std::string(), c.name);
    c.define(app);
    std::string what = app.get_description();
    for (std::size_t i = 0; i < c.aliases.size(); ++i)
    {
      what += fmt::format("{}'{}'{}", i == 0 ? " (also " : ", ", c.aliases[i], i + 1 == c.aliases.size() ? ")" : "");
    }
    line(ops::command_syntax(app), what);
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    {
      line(c.name + " " + ops::command_syntax(*sub), sub->get_description());
    }
  }
  return text;
}

bool SurveyShell::execute(const std::string& line)
{
  ++line_;
  try
  {
    const std::vector<std::string> words = split_command_words(line);
    if (!words.empty())
    {
      dispatch(words);
    }
  }
  catch (const std::exception& e)
  {
    std::cout << std::flush;
    std::cerr << "error: " << e.what() << std::endl;
  }
  publish_cot();
  std::cout << std::flush;
  return !quit_;
}

void SurveyShell::set_cot_feed(ops::CotFeed* feed)
{
  cot_ = feed;
  cot_dirty_ = true;
  publish_cot();
}

void SurveyShell::publish_cot()
{
  if (cot_ == nullptr || !cot_dirty_)
  {
    return;
  }
  cot_dirty_ = false;
  try
  {
    if (session_exists())
    {
      // The very events `export --format cot` writes and `cot-send` sends; the feed keeps only
      // those that differ from what it was given last.
      (void)cot_->post(ops::project_cot_events(project_, session_));
    }
  }
  catch (const std::exception& e)
  {
    std::cerr << "cot: error: " << e.what() << std::endl;
  }
}

void SurveyShell::dispatch(const std::vector<std::string>& words)
{
  const std::vector<Command> table = commands(this);
  const auto it = std::find_if(table.begin(), table.end(), [&](const Command& c) {
    return c.name == words.front() || std::find(c.aliases.begin(), c.aliases.end(), words.front()) != c.aliases.end();
  });
  if (it == table.end())
  {
    std::string names;
    for (const Command& c : table)
    {
      names += (names.empty() ? "" : ", ") + c.name;
    }
    throw UsageError(fmt::format("'{}' is not a survey command (expected one of: {}; 'help' shows their syntax)",
      words.front(), names));
  }
  ops::set_display_units(units_); // a line's --units holds for that line only
  CLI::App app(std::string(), it->name);
  it->define(app);
  // CLI11 takes the arguments last first.
  std::vector<std::string> args(words.rbegin(), words.rend() - 1);
  try
  {
    app.parse(args);
  }
  catch (const CLI::CallForHelp&)
  {
    std::cout << app.help();
  }
  catch (const CLI::ParseError& e)
  {
    throw UsageError(fmt::format("{}: {} (see 'help {}')", it->name, e.what(), it->name));
  }
}

bool SurveyShell::session_exists() const
{
  const std::vector<storage::SessionInfo> all = project_.sessions();
  return std::any_of(all.begin(), all.end(), [&](const storage::SessionInfo& s) { return s.name == session_; });
}

void SurveyShell::require_session(std::string_view what) const
{
  if (!session_exists())
  {
    throw UsageError(fmt::format("session '{}' has no shots yet (expected {})", session_, what));
  }
}

std::vector<storage::TargetRow> SurveyShell::targets(bool raw) const
{
  return session_exists() ? project_.targets(session_, raw) : std::vector<storage::TargetRow>{};
}

ops::LoadedScene SurveyShell::scene(bool raw, bool covariances) const
{
  ops::LoadedScene loaded = ops::scene_of_session(project_, session_, raw, covariances);
  add_ground(loaded.scene);
  return loaded;
}

void SurveyShell::set_ground(ops::GroundRequest request)
{
  ground_cache_.reset();
  ground_request_.reset();
  if (!request.terrain.empty() || !request.imagery.empty())
  {
    ground_request_ = std::move(request);
  }
  dirty_ = true;
}

void SurveyShell::add_ground(viz::SceneData& scene) const
{
  if (!ground_request_ || (scene.observers.empty() && scene.targets.empty() && scene.references.empty()))
  {
    return; // an empty survey has no frame yet
  }
  const Geodetic origin = scene.frame_origin();
  const ops::GroundExtent e = ops::ground_extent(scene);
  const bool inside = ground_cache_ && ground_cache_->origin.lat == origin.lat && ground_cache_->origin.lon == origin.lon &&
                      ground_cache_->origin.h == origin.h && e.west >= ground_cache_->extent.west &&
                      e.east <= ground_cache_->extent.east && e.south >= ground_cache_->extent.south &&
                      e.north <= ground_cache_->extent.north;
  if (!inside)
  {
    viz::SceneData probe = scene;
    try
    {
      ops::add_ground(probe, *ground_request_);
    }
    catch (const Error& error)
    {
      std::cerr << "tnav: warning: no terrain or imagery from now on: " << error.what() << std::endl;
      ground_request_.reset();
      ground_cache_.reset();
      return;
    }
    ground_cache_ = GroundCache{origin, e, std::move(*probe.ground)};
  }
  scene.ground = ground_cache_->ground;
}

void SurveyShell::cmd_list(const ops::TargetsOptions& o)
{
  const ops::CrsOutput crs_output(session_exists() ? ops::with_session_crs(o.crs, project_, project_.session(session_))
                                                   : ops::with_project_crs(o.crs, project_));
  const ops::CrsOutput* crs = crs_output.active() ? &crs_output : nullptr;
  if (!o.track.empty())
  {
    require_session("a target's shots");
    ops::print_track(project_, project_.session(session_), o.track, o.raw, o.json, crs);
    return;
  }
  if (o.shots)
  {
    // Every shot, the deleted ones with their flag.
    const std::vector<storage::TargetRow> all =
      session_exists() ? project_.targets(session_, o.raw, true) : std::vector<storage::TargetRow>{};
    ops::print_json(ops::targets_json(all, crs));
    return;
  }
  const std::vector<storage::TargetRow> rows = targets(o.raw);
  const std::vector<storage::NamedTarget> named = storage::name_targets(rows);
  if (o.json)
  {
    ops::print_json(ops::targets_json(std::span<const storage::NamedTarget>(named), crs));
    return;
  }
  std::cout << fmt::format("session '{}': {} targets ({} shots)\n", session_, named.size(), rows.size());
  if (!named.empty())
  {
    std::cout << ops::targets_table(named, crs);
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

void SurveyShell::cmd_uncalibrate()
{
  if (!session_exists() || !project_.active_calibration(session_))
  {
    throw UsageError(fmt::format("session '{}' has no active calibration", session_));
  }
  project_.remove_calibration(session_);
  changed();
  std::cout << fmt::format("session '{}' is uncalibrated; its targets were recomputed from the raw observations\n",
    session_);
}

void SurveyShell::cmd_snapshot(const ops::SnapshotCommandOptions& o)
{
  const std::filesystem::path png = ops::snapshot_output(o);
  const ops::KeptFile keep[] = {{project_.file(), "the project file"}};
  if (window_ != nullptr)
  {
    if (ops::picture_options_given(o))
    {
      throw UsageError("the snapshot is the window as shown (press 1-4 in it for the view); the picture's options "
                       "go without a window");
    }
    refresh_window();
    ops::write_file(png, [&](ops::PendingFile& f) { window_->screenshot(f.path()); }, keep);
    std::cout << fmt::format("wrote {} (the window, {} targets)\n", png.string(), window_->shown_targets());
    return;
  }
  (void)ops::snapshot_options(o); // its usage errors before the scene is read
  const ops::LoadedScene loaded = scene(o.raw, true);
  const viz::SnapshotOptions options = ops::write_snapshot(loaded, o, keep);
  std::cout << fmt::format("wrote {} ({}x{}, {} targets)\n", png.string(), options.size.width, options.size.height,
    loaded.scene.targets.size());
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
    print_stream_health();
  }
  if (cot_ != nullptr)
  {
    const ops::CotFeed::Status c = cot_->status();
    std::cout << fmt::format("cot: {} ({} sent, {} waiting{}{}){}\n", cot_->url(), c.sent, c.waiting,
      c.dropped > 0 ? fmt::format(", {} dropped from a full queue", c.dropped) : std::string(),
      c.connections > 1 ? fmt::format(", {} connections", c.connections) : std::string(),
      c.last_error.empty() ? std::string() : "; last error: " + c.last_error);
  }
  if (window_ != nullptr)
  {
    health_shown_ = {}; // the overlay's health as of now
    refresh_window();
    const std::string health = window_->shown_stream_health();
    const std::vector<std::string> labels = window_->shown_labels();
    std::cout << fmt::format("window: {} targets shown{}; labels: {}\n", window_->shown_targets(),
      health.empty() ? "" : fmt::format("; the stream's health in its overlay ({} lines)",
                                          std::count(health.begin(), health.end(), '\n') + 1),
      labels.empty() ? std::string("none") : fmt::format("{}", fmt::join(labels, ", ")));
  }
  else
  {
    std::cout << "window: none\n";
  }
}

void SurveyShell::cmd_stream()
{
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

void SurveyShell::print_stream_health() const
{
  for (const std::string& line : stream_health())
  {
    std::cout << "  " << line << '\n';
  }
}

std::vector<std::string> SurveyShell::stream_health() const
{
  std::vector<std::string> out;
  if (link_ == nullptr)
  {
    return out;
  }
  const bool gpsd = is_gpsd_url(stream_);
  const StreamLink::Health h = link_->health();
  const NmeaHealth& r = h.reader;
  const auto now = std::chrono::steady_clock::now();
  if (r.gga_quality < 0)
  {
    out.push_back(gpsd ? "fix: no TPV report yet" : "fix: no GGA yet");
  }
  else
  {
    out.push_back(fmt::format("fix: quality {} ({}), {} satellites, HDOP {}", r.gga_quality,
      gga_quality_name(r.gga_quality), r.satellites < 0 ? std::string("?") : std::to_string(r.satellites),
      std::isnan(r.hdop) ? std::string("?") : fmt::format("{:.1f}", r.hdop)));
  }
  const auto age = [&](const std::optional<std::chrono::steady_clock::time_point>& at, double behind) {
    if (!at)
    {
      return std::string("none yet");
    }
    return fmt::format("{:.1f} s ago ({:.2f} s behind the stream clock)",
      std::chrono::duration<double>(now - *at).count(), behind);
  };
  out.push_back(fmt::format("last fix: {}", age(h.fix_read_at, r.fix_behind)));
  out.push_back(fmt::format("last attitude: {}", age(h.attitude_read_at, r.attitude_behind)));
  out.push_back(fmt::format("shots: {} waiting, {} stored", r.waiting, stream_stored_));
  const NmeaCounts& c = h.counts;
  out.push_back(fmt::format("lines: {} read, {} sentences not used", c.lines, c.unknown));
  out.push_back(fmt::format("bad: {} checksum, {} malformed, {} rejected shots, {} with noise", c.bad_checksum,
    c.malformed, c.rejected, c.noise));
  if (gpsd)
  {
    out.push_back(fmt::format("gpsd: {} reports read, {} device sentences they carry", c.gpsd_reports,
      c.gpsd_carried));
  }
  std::string date = "none yet (for a log without RMC: 'date YYYY-MM-DD')";
  if (r.dated && !r.date_given)
  {
    date = gpsd ? "from gpsd's TPV" : "from RMC";
  }
  else if (date_given_)
  {
    date = iso_date(*date_given_) + " (given)";
  }
  out.push_back(fmt::format("date: {}", date));
  return out;
}

void SurveyShell::give_date(std::chrono::year_month_day date)
{
  date_given_ = date;
  if (link_ != nullptr)
  {
    link_->give_date(date);
  }
}

void SurveyShell::cmd_date(const std::string& text)
{
  if (stream_.empty())
  {
    throw UsageError("there is no stream to date (expected 'tnav survey FILE --input SOURCE')");
  }
  std::chrono::year_month_day date;
  try
  {
    date = parse_date(text, "date");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
  if (stream_end_)
  {
    throw UsageError("the stream has ended: a date changes none of its shots now");
  }
  give_date(date);
  std::cout << fmt::format("stream date: {} (UTC, the stream's first day; an RMC's date wins once it comes)\n",
    iso_date(date));
}

void SurveyShell::set_window(SurveyWindow* window)
{
  window_ = window;
  dirty_ = true;
}

void SurveyShell::refresh_window()
{
  if (window_ != nullptr && link_ != nullptr &&
      std::chrono::steady_clock::now() - health_shown_ >= std::chrono::milliseconds(500))
  {
    health_shown_ = std::chrono::steady_clock::now();
    std::string text = fmt::format("stream: {} ({})", stream_, stream_end_ ? "ended" : "live");
    for (const std::string& line : stream_health())
    {
      text += '\n' + line;
    }
    window_->show_stream_health(text);
  }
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
