#pragma once
/// @file
/// The commands of `tnav survey`: one SurveyShell holds the open project, the session, the
/// observer's pose and the shots of this run. It runs on one thread (the main, GUI one); the
/// shell's input and the device stream reach it through the main thread's queue (cmd_survey.cpp).
///
/// Every command is a CLI11 definition. A command that has a subcommand (calibrate, export,
/// list/targets, measure, rename, snapshot) is built by the same function as `tnav <command>`
/// (tnav/ops/command.hpp), so it takes that subcommand's options with the same help; the shell
/// supplies the project and the session. `help` is generated from the definitions.
/// survey_shell.cpp holds the command table, the parsing, the help and the commands shared with
/// the subcommands; survey_shots.cpp the shell's own commands (the observer, shots, sightings).

#include <tnav/ops/cot_send.hpp>
#include <tnav/ops/edit.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/ground.hpp>
#include <tnav/ops/scene_source.hpp>
#include <tnav/ops/snapshot.hpp>
#include <tnav/ops/targets.hpp>

#include <tnav/core/io/nmea.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace tnav::app
{

/// What the shell asks of the live window. Called on the window's (main) thread only.
class SurveyWindow
{
public:
  virtual ~SurveyWindow() = default;
  /// Shows this scene instead of the last one; a measurement between two of its targets takes its
  /// uncertainty from their derived shots (`LoadedScene::difference`).
  virtual void show(const ops::LoadedScene& scene) = 0;
  /// How many targets the window shows now.
  [[nodiscard]] virtual std::size_t shown_targets() const = 0;
  /// The target and reference labels the window draws now (those its declutter kept).
  [[nodiscard]] virtual std::vector<std::string> shown_labels() const = 0;
  /// Writes the window's picture to `png`.
  virtual void screenshot(const std::filesystem::path& png) = 0;
  /// Shows the stream's health (SurveyShell::stream_health, one line each) in the window's
  /// overlay; empty hides it.
  virtual void show_stream_health(const std::string& text) = 0;
  /// The stream's health the overlay shows now (empty when hidden).
  [[nodiscard]] virtual std::string shown_stream_health() const = 0;
};

/// What the stream thread and the shell share, under one mutex: the date the shell gives the
/// stream's reader (taken by the stream thread before its next line), and the stream's health as
/// the reader last saw it (published by the stream thread after each chunk it reads).
class StreamLink
{
public:
  struct Health
  {
    NmeaHealth reader;
    NmeaCounts counts;
    /// When (on this machine's clock) the latest usable fix and attitude sample were read.
    std::optional<std::chrono::steady_clock::time_point> fix_read_at;
    std::optional<std::chrono::steady_clock::time_point> attitude_read_at;
  };
  /// From the shell's (main) thread.
  void give_date(std::chrono::year_month_day date);
  /// From the stream thread: the date given since the last call, if any.
  [[nodiscard]] std::optional<std::chrono::year_month_day> take_date();
  /// From the stream thread: the reader's state now.
  void publish(const NmeaReader& reader);
  [[nodiscard]] Health health() const;

private:
  mutable std::mutex mutex_;
  std::optional<std::chrono::year_month_day> date_;
  Health health_;
};

/// Where the observer is and how the boresight points.
struct ObserverPose
{
  Geodetic position;
  Attitude attitude;
  std::string from; ///< "typed" or "stream (time)"
};

class SurveyShell
{
public:
  /// `stream`: the --input source, empty when there is none.
  SurveyShell(storage::Project project, std::string session, SensorModel model, std::string stream);

  /// Runs one command line (`#` starts a comment). Answers go to stdout, a bad command's message
  /// to stderr ("error: ..."), and the shell goes on. Returns false for `quit`. Never throws.
  bool execute(const std::string& line);
  /// A shot from the stream: stored at once (as the armed name, if `shoot next NAME` armed one).
  void stream_shot(const NmeaShot& shot);
  /// A line of the stream that was not used (bad checksum, malformed, rejected shot).
  void stream_issue(const NmeaIssue& issue);
  /// The stream reached its end.
  void stream_ended(const NmeaCounts& counts);
  /// The link to the stream thread (its health, the date given), or none.
  void set_stream_link(StreamLink* link) { link_ = link; }
  /// Gives the stream the UTC date of its first day (the `date` command, `--date`).
  void give_date(std::chrono::year_month_day date);

  /// The window to keep up to date, or none.
  void set_window(SurveyWindow* window);
  /// The terrain and imagery under the window's and the snapshot's scene (ops ground.hpp); read
  /// again only when the survey grows out of the area last read.
  void set_ground(ops::GroundRequest request);
  /// The team feed (`--cot`) to give the session's targets to, or none. Setting one gives it
  /// every target of the session at once; after that each command or stream shot that changes
  /// the session gives it the targets it changed (the feed sends only what differs).
  void set_cot_feed(ops::CotFeed* feed);
  /// Shows the current state in the window if something changed since it was last shown, and
  /// the stream's health in its overlay (at most twice a second).
  void refresh_window();
  /// The stream's health, one line each, as `status` prints them and the window's overlay shows
  /// them: the fix quality, satellites and HDOP, the age of the last fix and attitude, the shots
  /// waiting and stored, the lines read and bad, the date. Empty without a stream.
  [[nodiscard]] std::vector<std::string> stream_health() const;

  /// Every command with its syntax and what it does, one per line (generated from the commands'
  /// CLI11 definitions).
  [[nodiscard]] static std::string help_text();
  [[nodiscard]] const std::string& session() const noexcept { return session_; }

private:
  /// One command: its name, other names, and its CLI11 definition (options and the callback that
  /// runs it on this shell), built afresh for every line.
  struct Command
  {
    std::string name;
    std::vector<std::string> aliases;
    std::function<void(CLI::App&)> define;
  };
  /// The command table, in the order `help` lists it; `shell` may be null (for the help, which
  /// runs nothing).
  static std::vector<Command> commands(SurveyShell* shell);
  /// The shell's own commands for the observer, shots and sightings (survey_shots.cpp).
  static std::vector<Command> shot_commands(SurveyShell* shell);

  void dispatch(const std::vector<std::string>& words);
  /// The session changed: the window and the team feed are brought up to date.
  void changed()
  {
    dirty_ = true;
    cot_dirty_ = true;
  }
  /// Gives the feed the session's targets if the session changed since it last did.
  void publish_cot();
  /// A UsageError saying the session has no shots yet (`what` it needs) unless it exists.
  void require_session(std::string_view what) const;
  void cmd_list(const ops::TargetsOptions& options);
  void cmd_snapshot(const ops::SnapshotCommandOptions& options);
  void cmd_uncalibrate();
  void cmd_status();
  void cmd_stream();
  void cmd_date(const std::string& text);
  void print_stream_health() const;
  // The shell's own commands (survey_shots.cpp).
  void show_observer() const;
  void set_observer(ObserverPose pose, std::string_view what = "observer");
  void add_reference(const std::string& name, const std::string& position, const std::string& sigma,
    const std::string& crs = {}, bool strict = false);
  void arm(const std::string& name);
  void shoot(SightingKind kind, std::string name, std::vector<std::string> words,
    std::optional<Motion> motion = std::nullopt);
  void name_last(const std::string& name);
  void undo();
  void cmd_uncertainty(const std::string& name);

  /// Stores one sighting as its own transaction (with the 1-sigmas its stream reported, if any),
  /// reports it, and remembers it for undo. Reads back only that shot's target.
  void store(Sighting sighting, const std::string& source, const std::string& prefix, const ShotSigma& reported = {});
  [[nodiscard]] bool session_exists() const;
  [[nodiscard]] std::vector<storage::TargetRow> targets(bool raw = false) const;
  [[nodiscard]] ops::LoadedScene scene(bool raw = false, bool covariances = true) const;
  void add_ground(viz::SceneData& scene) const;
  /// The next free name T1, T2, ...: the session's names are read once (at the first call), then
  /// kept up to date by this shell, so a numbered shot costs the same in a session of any size.
  [[nodiscard]] std::string next_target_name();
  void note_name(const std::string& name);
  /// After a rename of `from` to `to`: the run's shots follow it.
  void renamed(const std::string& from, const std::string& to);

  storage::Project project_;
  mutable std::optional<ops::GroundRequest> ground_request_; ///< dropped after a failure to read it
  struct GroundCache
  {
    Geodetic origin;
    ops::GroundExtent extent;
    viz::SceneGround ground;
  };
  mutable std::optional<GroundCache> ground_cache_;
  std::string session_;
  SensorModel model_;
  /// The display units of `tnav survey --units/--angle-units`, in force again at every line.
  ops::DisplayUnits units_ = ops::display_units();
  std::string stream_;
  std::optional<ObserverPose> observer_;
  std::vector<ops::StoredShot> shots_; ///< of this run, for undo
  std::optional<std::string> armed_name_;
  std::optional<std::set<std::string>> used_names_; ///< read at the first numbered name
  std::size_t next_number_ = 1;
  std::size_t line_ = 0;
  std::size_t stream_shots_ = 0;
  std::size_t stream_issues_ = 0;
  std::size_t stream_stored_ = 0;
  std::optional<std::chrono::year_month_day> date_given_;
  StreamLink* link_ = nullptr;
  std::optional<NmeaCounts> stream_end_;
  SurveyWindow* window_ = nullptr;
  std::chrono::steady_clock::time_point health_shown_{}; ///< when the overlay's health was last updated
  bool dirty_ = true;
  ops::CotFeed* cot_ = nullptr;
  bool cot_dirty_ = false;
  bool quit_ = false;
};

/// Names the stream reader gives shots that carry no name (PTNAV): the shell numbers them T1,
/// T2, ... with the typed shots instead.
inline constexpr std::string_view kUnnamedStreamPrefix = "\x01unnamed";

} // namespace tnav::app
