#pragma once
/// @file
/// The commands of `tnav survey`: one SurveyShell holds the open project, the session, the
/// observer's pose and the shots of this run. It runs on one thread (the main, GUI one); the
/// shell's input and the device stream reach it through the main thread's queue (cmd_survey.cpp).

#include <tnav/ops/scene_source.hpp>

#include <tnav/core/io/nmea.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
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
  /// Writes the window's picture to `png`.
  virtual void screenshot(const std::filesystem::path& png) = 0;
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

  /// The window to keep up to date, or none.
  void set_window(SurveyWindow* window);
  /// Shows the current state in the window if something changed since it was last shown.
  void refresh_window();

  /// Every command with its syntax, one per line.
  [[nodiscard]] static std::string help_text();
  [[nodiscard]] const std::string& session() const noexcept { return session_; }

private:
  struct Shot
  {
    std::int64_t observation_id = 0;
    std::string name;
    SightingKind kind = SightingKind::target;
  };

  void dispatch(const std::vector<std::string>& args);
  void cmd_observer(const std::vector<std::string>& args);
  void cmd_attitude(const std::vector<std::string>& args);
  void cmd_reference(const std::vector<std::string>& args);
  void cmd_shoot(const std::vector<std::string>& args, SightingKind kind);
  void cmd_name(const std::vector<std::string>& args);
  void cmd_rename(const std::vector<std::string>& args);
  void cmd_measure(const std::vector<std::string>& args);
  void cmd_list(const std::vector<std::string>& args);
  void cmd_undo();
  void cmd_uncertainty(const std::vector<std::string>& args);
  void cmd_calibrate(const std::vector<std::string>& args);
  void cmd_uncalibrate();
  void cmd_snapshot(const std::vector<std::string>& args);
  void cmd_export(const std::vector<std::string>& args);
  void cmd_status();
  void cmd_stream(const std::vector<std::string>& args);

  /// Stores one sighting as its own transaction (with the 1-sigmas its stream reported, if any),
  /// reports it, and remembers it for undo.
  void store(Sighting sighting, const std::string& source, const std::string& prefix, const ShotSigma& reported = {});
  [[nodiscard]] bool session_exists() const;
  [[nodiscard]] std::string next_target_name() const;
  [[nodiscard]] std::vector<storage::TargetRow> targets() const;
  [[nodiscard]] ops::LoadedScene scene() const;

  storage::Project project_;
  std::string session_;
  SensorModel model_;
  std::string stream_;
  std::optional<ObserverPose> observer_;
  std::vector<Shot> shots_; ///< of this run, for undo
  std::optional<std::string> armed_name_;
  std::size_t line_ = 0;
  std::size_t stream_shots_ = 0;
  std::size_t stream_issues_ = 0;
  std::optional<NmeaCounts> stream_end_;
  SurveyWindow* window_ = nullptr;
  bool dirty_ = true;
};

/// Names the stream reader gives shots that carry no name (PTNAV): the shell numbers them T1,
/// T2, ... with the typed shots instead.
inline constexpr std::string_view kUnnamedStreamPrefix = "\x01unnamed";

} // namespace tnav::app
