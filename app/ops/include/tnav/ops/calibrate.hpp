#pragma once
/// @file
/// Calibrating a stored session: the operation and the one CLI11 definition of `tnav calibrate`
/// and the survey shell's `calibrate` (command.hpp).

#include <tnav/ops/command.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/calibrate.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/project.hpp>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tnav::ops
{

/// A calibration computed and stored for a session.
struct SessionCalibration
{
  CalibrationResult result;
  SensorModel model;      ///< the model it was estimated under
  SensorModel calibrated; ///< the model after it, under which the session's targets' figures are now
  std::int64_t id = 0;    ///< of the stored calibration
  /// Keys a method adds to its report and JSON (self: stations, targets, what it cannot see).
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};

/// Calibrates `session` against its reference sightings with `method` and `unknowns`, under
/// `model` (none: the session's own, as imported), stores the calibration with its report and
/// the calibrated model, and recomputes the session's targets. Throws tnav::Error naming the file
/// and session when it has no sightings of a reference point; what `calibrate` throws when the
/// sightings cannot determine an unknown.
/// `exclude`: lines of reference sightings left out (`without_lines`). `per_station`: each
/// observer set-up whose reference sightings determine the unknowns also gets a calibration of
/// its own from them alone (`Calibration::stations`), which corrects its shots; the others keep
/// the session's, from every sighting (the report lists both and why a set-up has none).
SessionCalibration calibrate_session(storage::Project& project, const std::string& session, CalibrationMethod method,
  const Unknowns& unknowns, const std::optional<SensorModel>& model, std::span<const std::size_t> exclude = {},
  bool per_station = false);

/// `calibrate_session` with the self method (self_calibrate.cpp): the session's static targets
/// shot from several stations (core self_calibrate.hpp), its reference sightings with them.
SessionCalibration self_calibrate_session(storage::Project& project, const std::string& session, const Unknowns& unknowns,
  const std::optional<SensorModel>& model, std::span<const std::size_t> exclude);

/// `calibrate --json`'s object: the estimator's report with `calibration_id` and `session`.
/// Stores `out.result` as the session's active calibration: its report (with `out.extra`), the
/// model it ran under and the calibrated model (set in `out`), and its id in `out.id`. The one
/// store of every method.
void store_session_calibration(storage::Project& project, const std::string& session, SessionCalibration& out);

[[nodiscard]] nlohmann::ordered_json calibration_json(const SessionCalibration& c, const std::string& session);

/// The options of `calibrate`, as typed.
struct CalibrateOptions
{
  std::string source;      ///< subcommand: FILE.gpkg or OBS.csv
  std::string session;     ///< subcommand: --session
  std::string references;  ///< subcommand, with an observation CSV: --references
  std::string references_crs; ///< subcommand: --references-crs
  bool strict_crs = false;    ///< subcommand: --strict-crs
  std::string method;      ///< --method (empty: full)
  std::string method_word; ///< the shell: `calibrate METHOD`
  std::string estimate;
  std::string exclude;     ///< --exclude LINE,...: reference sightings left out
  bool per_station = false; ///< --per-station: each set-up calibrated on its own where its sightings allow
  bool json = false;
  SensorOptions sensor;
};

/// The definition of `calibrate`: --method, --estimate, --json and the sensor options; the
/// subcommand adds its source (a project file or an observation CSV), --session and --references,
/// the shell the method as a word (`calibrate exact`).
void define_calibrate(CLI::App& cmd, CalibrateOptions& options, Front front);

/// The lines --exclude names (UsageError when it is not a list of line numbers > 0).
[[nodiscard]] std::vector<std::size_t> excluded_lines(const CalibrateOptions& options);
/// `sightings` without the reference sightings of the `lines` of their source (all of them when
/// several sources share a line number). Throws UsageError naming a line that is no reference
/// sighting's; `where` names the source in it.
[[nodiscard]] std::vector<Sighting> without_lines(
  std::vector<Sighting> sightings, std::span<const std::size_t> lines, const std::string& where);

/// The largest relative and absolute difference between a reference sighting's measured range and
/// the distance from its observer to the known point that is not a gross error: a range finder
/// off by more than both is not miscalibrated but wrong (another object in the beam, a typo).
inline constexpr double kGrossRangeFraction = 0.1;
inline constexpr double kGrossRangeMetres = 10.0;

/// Throws tnav::Error naming `where`, the line, the point, the range and the distance for the first
/// sighting whose range is a gross error (kGrossRange*), pointing at `--exclude LINE`: every
/// estimator would otherwise fit it, and without the range scale among the unknowns none of them
/// would even notice it.
void check_reference_ranges(std::span<const ReferenceSighting> pairs, const std::string& where);

/// The method and unknowns the options name (UsageError naming the option when they are not valid).
[[nodiscard]] CalibrationMethod calibration_method(const CalibrateOptions& options);
[[nodiscard]] Unknowns calibration_unknowns(const CalibrateOptions& options);

/// Calibrates `session` of `project` as the options say (the session's own model unless sensor
/// options are given) and prints the report, or its JSON object with --json.
void run_calibrate(storage::Project& project, const std::string& session, const CalibrateOptions& options);

} // namespace tnav::ops
