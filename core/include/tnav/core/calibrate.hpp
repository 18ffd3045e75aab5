#pragma once
/// @file
/// Estimating the observer's systematic errors from sightings of reference points whose positions
/// are known (paper section 4, docs/method.md section 6). Three estimators share one result type:
/// - `paper`: the linearised least squares of the paper's eq. 38, as published (heading, pitch);
/// - `exact`: the closed form of one sighting (true heading and pitch from the vector to the
///   reference, range scale from its length), averaged over the sightings given;
/// - `full`: weighted Gauss-Newton over any sightings of any reference points, for heading and
///   pitch bias and, when asked and observable, range scale and horizontal and vertical observer
///   offset, with a rank check, a chi-square test and Baarda's w-test for blunders;
/// - `track`: a heading and pitch bias that drifts over the session, followed over the sightings
///   in time order (`track_bias`, smoothed); the calibration carries the bias epochs;
/// - `self`: without known points, from static targets shot from several stations
///   (self_calibrate.hpp `self_calibrate`; `calibrate` refuses it, having no target shots).

#include <tnav/core/calibration.hpp>
#include <tnav/core/uncertainty.hpp>

#include <Eigen/Core>

#include <span>
#include <string>
#include <vector>

namespace tnav
{

/// One laser shot at a reference point whose true position is known.
struct ReferenceSighting
{
  Observation observation; ///< as measured
  Geodetic reference;      ///< the known position of the point aimed at
  double reference_sigma = 0.05; ///< 1-sigma error of the known position, per axis (metres)
  std::string name;        ///< the reference point's label, for messages
  std::size_t line = 0;    ///< where the sighting came from (0 if unknown), for messages
};

enum class CalibrationMethod
{
  paper,
  exact,
  full,
  track,
  self, ///< without known points, from targets shot from several stations (self_calibrate.hpp)
};

/// `"paper"`, `"exact"`, `"full"`, `"track"` or `"self"`.
[[nodiscard]] std::string_view to_string(CalibrationMethod method);
/// Parses a method name; throws ParseError naming `field` otherwise.
[[nodiscard]] CalibrationMethod parse_calibration_method(std::string_view text, std::string_view field);

/// The unknowns beyond heading and pitch bias (which are always estimated).
struct Unknowns
{
  bool scale = false;     ///< range scale factor (measured / true)
  bool offset = false;    ///< horizontal (east, north) observer offset
  bool offset_up = false; ///< vertical observer offset

  /// Parses the `--estimate` list (docs/user-guide.md): comma-separated `scale`, `offset`, `offset-up`.
  [[nodiscard]] static Unknowns parse(std::string_view text, std::string_view field);
};

/// What one sighting says after the calibration.
struct SightingResidual
{
  std::string name;
  std::size_t line = 0;
  double heading_deg = 0; ///< measured - predicted heading after calibration (degrees)
  double pitch_deg = 0;   ///< measured - predicted pitch after calibration (degrees)
  double range_m = 0;     ///< measured - predicted range after calibration (metres)
  /// The corrected sighting's computed reference position minus the known one (ENU at the
  /// observer, metres).
  Vector3 position_enu = Vector3::Zero();
  double w_max = 0;       ///< largest |w| of Baarda's test over the sighting's observations
  bool blunder = false;   ///< |w| above the critical value 3.29 (two-sided, alpha = 0.001)
};

/// The result of every estimator.
struct CalibrationResult
{
  CalibrationMethod method = CalibrationMethod::full;
  Calibration calibration;
  /// Names of the estimated parameters, in the order of `covariance`: heading_bias_deg,
  /// pitch_bias_deg, then range_scale, offset_east_m, offset_north_m, offset_up_m as estimated.
  std::vector<std::string> parameters;
  /// A-priori covariance of the estimated parameters (degrees, dimensionless, metres squared).
  Eigen::MatrixXd covariance;
  std::vector<SightingResidual> residuals;
  double residual_rms_m = 0; ///< RMS of |position_enu| over the sightings (metres)
  int degrees_of_freedom = 0;
  double chi_square = 0;      ///< sum of squared standardized residuals
  double chi_square_limit = 0; ///< 99 % quantile of chi-square with `degrees_of_freedom`
  double variance_factor = 0; ///< a-posteriori variance factor chi_square / dof (1 when the model fits)
  int iterations = 0;         ///< Gauss-Newton iterations (full)
  std::string verdict;        ///< one line: "ok", or what is wrong and with which sightings

  /// 1-sigma of a parameter by name, or NaN when not estimated.
  [[nodiscard]] double sigma_of(std::string_view parameter) const;
};

/// Estimates the calibration. `model` gives the a-priori errors that weight the sightings (its
/// systematic parts count as noise where they are not estimated). Throws ParseError with a
/// message saying why when the sightings are too few, when `unknowns` ask for what `method` does
/// not estimate, or when a requested unknown is not observable from the sightings' geometry.
/// `track` sorts the sightings by time and needs them at two distinct times at least; its
/// calibration's `track` holds the smoothed bias at each sighting's time, its `heading_bias` and
/// `pitch_bias` their mean, its covariance the mean variance of the epochs.
[[nodiscard]] CalibrationResult calibrate(std::span<const ReferenceSighting> sightings, CalibrationMethod method,
  Unknowns unknowns, const SensorModel& model);

/// The sensor model after a calibration: the estimated systematic parts are replaced by the
/// calibration's 1-sigma uncertainty, so that targets corrected by it get the right covariance.
/// For a tracked calibration that is the epochs' mean 1-sigma; a shot's own time gives its own
/// (shot.hpp `shot_model`).
[[nodiscard]] SensorModel calibrated_model(const SensorModel& model, const CalibrationResult& result);

/// The same for one set-up's own calibration (its `sigmas`): `model` with the parameters it
/// estimated replaced by their 1-sigma.
[[nodiscard]] SensorModel calibrated_model(const SensorModel& model, const StationCalibration& station);

/// A set-up's own calibration from a calibration of its sightings alone: its values and the
/// 1-sigma of each parameter it estimated.
[[nodiscard]] StationCalibration station_calibration(std::int64_t station, const CalibrationResult& result);

/// Tracking a time-varying attitude error (the paper's conditions 4-6): a Kalman filter with a
/// random-walk heading and pitch bias over reference sightings in time order, each measuring the
/// bias by the exact closed form, followed by a Rauch-Tung-Striebel smoother for review.
struct BiasTrackOptions
{
  double process_noise_deg2_per_s = 4e-4; ///< random-walk spectral density of each bias (deg^2 / s)
  double initial_sigma_deg = 1.0;          ///< prior 1-sigma of each bias
  bool smooth = true;                      ///< run the RTS smoother after the filter
};

/// The bias estimate at one reference sighting's time: `BiasEstimate` of calibration.hpp.

/// The filtered (or smoothed) biases at each sighting's time; sightings must be in time order.
[[nodiscard]] std::vector<BiasEstimate> track_bias(
  std::span<const ReferenceSighting> sightings, const SensorModel& model, const BiasTrackOptions& options = {});

/// The bias at `time`, linearly interpolated between the track's estimates (held constant before
/// the first and after the last).
[[nodiscard]] Calibration bias_at(std::span<const BiasEstimate> track, double time);

} // namespace tnav
