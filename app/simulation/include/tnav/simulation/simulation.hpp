#pragma once
/// @file
/// The paper's simulations (docs/method.md section 8) run on tnav's own positioning and calibration,
/// and the Monte Carlo machinery behind them.
///
/// Choices the paper leaves open, made here (and stated in docs/method.md section 8):
/// - observer at 45 N, 126 E, 200 m above the ellipsoid; one epoch per second;
/// - signs: the observer position error is +0.2 m north and +0.2 m east, the laser reads 0.15 %
///   long, the attitude errors are +0.2 deg heading and +0.1 deg pitch (measured - true);
/// - the reference point lies at bearing 10 deg (settable), 1 deg above the horizon, at the
///   condition's range; its known position carries a fresh N(0, 0.05 m) error per axis at every
///   epoch (the reference's coordinates do not share the observer's GNSS error). The bearing
///   matters: the observer's position error across the line of sight to the reference, divided by
///   the reference's range, is the heading residual (docs/method.md section 8);
/// - figures 3 and 5 step the target's range by 10 m per epoch, 0 to 1 km, while the boresight
///   sways as the paper says; calibration in figures 4 and 5 is the paper's eq. 38 from that
///   epoch's one reference sighting.

#include <tnav/core/calibration.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tnav
{

struct PaperSimulationOptions
{
  std::uint64_t seed = 1;
  int fig4_epochs = 200;          ///< 4 periods of the 50 s attitude variation
  int monte_carlo_trials = 2000;  ///< for the error_at_1km figures of fig 5 and "beyond"
  double reference_bearing = 10;  ///< degrees from north, figures 4 and 5
};

/// One row of figure 3 or 5: target position error (metres, 3D) at a range, per condition.
struct RangeErrorRow
{
  double range = 0;
  std::array<double, 3> error{};
};

/// One row of figure 4: the true attitude error and, per condition, the calibration residual
/// (estimated minus true, degrees).
struct CalibrationResidualRow
{
  double time = 0;
  double true_heading_static = 0, true_pitch_static = 0;
  double true_heading_varying = 0, true_pitch_varying = 0;
  std::array<double, 6> heading_residual{};
  std::array<double, 6> pitch_residual{};
};

struct ResidualSummary
{
  double heading_rms = 0, pitch_rms = 0;          ///< degrees
  double heading_max_abs = 0, pitch_max_abs = 0;  ///< degrees
};

struct BeyondFigure
{
  std::string name;     ///< e.g. "exact_1ref_400m"
  std::string method;   ///< what it does, for the table
  double p50 = 0, p95 = 0; ///< target error at 1 km over the Monte Carlo trials (metres)
};

struct PaperSimulation
{
  std::vector<RangeErrorRow> fig3;
  std::vector<CalibrationResidualRow> fig4;
  std::vector<RangeErrorRow> fig5;
  std::array<double, 3> fig3_at_1km{};
  std::array<ResidualSummary, 6> fig4_summary{};
  /// Conditions 4-6 again, tracked by the Kalman filter over all epochs instead of one epoch each.
  std::array<ResidualSummary, 3> fig4_filter_summary{};
  /// RMS over Monte Carlo trials of the reference errors of the target error at 1 km.
  std::array<double, 3> fig5_at_1km_rms{};
  std::vector<BeyondFigure> beyond;
  double analytic_fig3_cond3_at_1km = 0; ///< docs/method.md section 4's formula, added linearly per source
};

/// Runs figures 3, 4 and 5 and the "beyond" comparisons. Deterministic for a seed.
[[nodiscard]] PaperSimulation simulate_paper(const PaperSimulationOptions& options);

/// Monte Carlo through the batch positioning path: `draws` perturbed copies of `truth` (each
/// error parameter of the target Jacobian drawn from N(0, variances[i]), angles in radians),
/// located in batches; returns the empirical ENU covariance of the target error (square metres),
/// in the frame at `truth`'s observer. Split across `threads` (0: one per hardware thread), each
/// with its own generator, so the result depends on the thread count as well as the seed.
[[nodiscard]] Matrix3 monte_carlo_covariance(const Observation& truth, std::span<const double, 7> variances,
  std::size_t draws, std::uint64_t seed, unsigned threads = 1);

/// A simulated survey in the paper's scenario, as the unit would record it, with the truth.
struct SurveySimulationOptions
{
  std::uint64_t seed = 1;
  double start_time = 1'797'242'400; ///< 2026-12-14T10:00:00Z (seconds since 1970)
  int static_targets = 12;
  bool moving_target = true;
  int reference_sightings = 5; ///< per reference point
  /// Observer stations. One: the paper's scenario as below. More: the stations stand on a circle
  /// about the paper's observer, about 500 m apart (neighbours), each with its `station` label
  /// (S1, S2, ...), and every static target is shot `shots_per_station` times from every station
  /// (the reference points, when there are any, from the first): a survey to self-calibrate.
  int stations = 1;
  int shots_per_station = 3;
  bool references = true; ///< with the two reference points (false: none, no reference sightings)
  double baseline = 500; ///< several stations: the distance between neighbours (metres)
  /// Each station's own GNSS height error (measured - true, metres; stations beyond the list:
  /// none), on top of the error common to every station: what `--estimate offset-up` finds.
  std::vector<double> station_height_errors;
};

struct SimulatedSurvey
{
  std::vector<Sighting> sightings;         ///< as measured: biased and noisy
  std::vector<ReferencePoint> references;  ///< the known coordinates (with their survey error)
  std::vector<Geodetic> truth;             ///< per sighting: the true position of what was shot
  Geodetic true_observer;  ///< the (first) station's true position
  std::vector<Geodetic> true_stations; ///< every station's true position
  /// The unit's true systematic errors (what a calibration should find).
  Calibration true_errors;
  /// The sensor model that describes the simulated unit: the paper's figures as the systematic
  /// parts, the per-shot noise as the random parts.
  SensorModel model;
};

/// The observer at 45 N 126 E, 200 m, its unit with the paper's errors as fixed biases (heading
/// +0.2 deg, pitch +0.1 deg, laser 0.15 % long, GNSS +0.2 m east and north) plus small random
/// noise per shot (0.01 deg, 0.01 deg, 0.02 m, 0.02 m); two reference points 400 m away, 90 deg
/// apart, whose coordinates carry a 0.05 m survey error; static targets within 1 km at assorted
/// heights; one target moving at about 6 m/s along a curve, shot every second for a minute.
/// With several stations (`SurveySimulationOptions::stations`), the static targets lie 300 to 700
/// m from the stations' centre, so that every station sees them within 1 km; the GNSS error is the
/// same +0.2 m east and north at every station.
[[nodiscard]] SimulatedSurvey simulate_survey(const SurveySimulationOptions& options);

/// Writes a survey's observations as tnav's observation CSV (docs/user-guide.md; ISO 8601 times),
/// with a `station` column when a sighting has a station label.
[[nodiscard]] std::string observations_csv(std::span<const Sighting> sightings);
/// The truth of a survey, one row per sighting in the order of observations_csv():
/// `time,kind,name,lat,lon,h` (what was really shot).
[[nodiscard]] std::string truth_csv(const SimulatedSurvey& survey);
/// Writes reference points as tnav's reference CSV (docs/user-guide.md; with sigma).
[[nodiscard]] std::string references_csv(std::span<const ReferencePoint> references);

/// Self-calibration over many seeds (`tnav simulate selfcal`): surveys of `simulate_survey` with
/// `stations` stations `baseline` apart, six common targets shot three times from each, no
/// reference point, self-calibrated for heading, pitch and range scale; beside it the same
/// surveys' first station calibrated (`full`, with the scale) against one reference point 400 m
/// away whose coordinates are good to 5 cm.
struct SelfCalibrationStudyOptions
{
  std::uint64_t first_seed = 1;
  int seeds = 200;
  int stations = 3;
  double baseline = 500;
};

/// One estimator's figures over the seeds.
struct StudyFigures
{
  double heading_rms = 0, pitch_rms = 0, scale_rms = 0;  ///< estimated - true (degrees, -)
  double heading_sigma = 0, pitch_sigma = 0, scale_sigma = 0; ///< RMS of the estimated 1-sigmas
  double within = 0; ///< fraction of seeds with heading and pitch within 0.02 deg, scale within 3e-4
  /// Targets' errors against the truth less the GNSS error common to every station (metres):
  /// RMS, 95th percentile, largest; and the total error (with it) RMS.
  double target_rms = 0, target_p95 = 0, target_max = 0, target_total_rms = 0;
  /// The largest of those errors' horizontal and vertical parts (metres).
  double target_horizontal_max = 0, target_vertical_max = 0;
};

struct SelfCalibrationStudy
{
  StudyFigures self;
  StudyFigures reference;
  int seeds = 0;
  int refused = 0; ///< seeds whose geometry the self-calibration refused
  std::string refusal; ///< the first refusal's reason
};

[[nodiscard]] SelfCalibrationStudy study_self_calibration(const SelfCalibrationStudyOptions& options);

} // namespace tnav
