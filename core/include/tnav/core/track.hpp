#pragma once
/// @file
/// Moving targets: the shots of one named target over time form a track. An interacting
/// multiple model filter (IMM) in the session's ENU frame estimates position and velocity at
/// every shot, with the measurement covariance of each shot from the uncertainty model (the random
/// part of the sensor model: the systematic part is shared by all shots of a set-up, so it moves
/// the whole track and is not noise between epochs); an IMM smoother gives the estimates for
/// review; speed and course come with their 1-sigma; a shot that no model explains (its
/// normalised innovation fails a chi-square gate under every model) is kept out of the estimate
/// and flagged.
///
/// Models (docs/method.md section 7), over the state [e, n, u, ve, vn, vu, ae, an, au]:
/// - *quiet*: constant velocity; between shots the velocity takes a white-noise acceleration of
///   spectral density `acceleration_psd` per axis, `Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]`;
///   it has no acceleration;
/// - *manoeuvring*: constant acceleration with a white-noise jerk of spectral density
///   `manoeuvre_psd` per axis (a turn, a climb, braking); what it takes in from the quiet model
///   has its own acceleration, widened by `manoeuvre_acceleration_sigma` per axis (a manoeuvre may
///   start at any shot);
/// - a Markov chain in continuous time switches between them, with mean stays of
///   `quiet_duration` and `manoeuvre_duration` seconds.
/// The first shot starts the track at its measured position with a velocity of 1-sigma
/// `initial_speed_sigma` per axis: large, so that the second shot sets the velocity (two-point
/// differencing) whatever the target's speed. The epochs report the models' combined position and
/// velocity (the first six components).

#include <tnav/core/geodesy.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/uncertainty.hpp>

#include <span>
#include <vector>

namespace tnav
{

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct TrackOptions
{
  /// The sensor model; only its random parts count (see above). Default: the paper's figures taken
  /// as random (0.2 m east and north, 0.2 deg heading, 0.1 deg pitch, 0.15 % of range).
  SensorModel model = paper_as_random();
  /// The quiet model's white-noise acceleration spectral density per axis (m^2/s^3): about the
  /// square of the accelerations expected over a second outside a manoeuvre; 1 suits a vehicle
  /// that drives or flies straight, or stands.
  double acceleration_psd = 1.0;
  /// The manoeuvring model's white-noise jerk spectral density per axis (m^2/s^5): about the
  /// square of the change of acceleration over a second. 30 follows turns of up to 3 g of an
  /// aircraft at 150 m/s (whose acceleration turns at 6 m/s^3) shot at 1 Hz. 0 leaves the
  /// manoeuvring model out: the quiet model alone, a plain Kalman filter and Rauch-Tung-Striebel
  /// smoother (the tracks before this model).
  double manoeuvre_psd = 30.0;
  /// 1-sigma per axis of the acceleration a manoeuvre may start with (m/s^2), and of the
  /// manoeuvring model's acceleration at the first shot. 15 m/s^2 (1.5 g) lets a 3 g turn start
  /// between two shots of 10 m noise without a gated shot, while a shot 40 m off a target shot
  /// with 1 m noise is still gated.
  double manoeuvre_acceleration_sigma = 15.0;
  /// Mean time the target stays quiet, and manoeuvres, before it switches (seconds).
  double quiet_duration = 20.0;
  double manoeuvre_duration = 10.0;
  /// 1-sigma of each velocity component at the first shot (m/s). Large (it was 20 before the
  /// manoeuvring model), so that a fast target is not gated at its second shot: the second shot
  /// then sets the velocity, with the two shots' covariances over dt.
  double initial_speed_sigma = 350.0;
  /// A shot whose normalised innovation squared exceeds the chi-square quantile of 3 degrees of
  /// freedom at this probability under every model is gated out. 0.999 gives 16.27.
  double gate_probability = 0.999;
  /// After this many gated shots in a row the track restarts at the next shot (the target did
  /// something the model does not allow, or the shots are of another target).
  int max_consecutive_gated = 3;

  [[nodiscard]] static SensorModel paper_as_random();
};

/// The estimate at one shot.
struct TrackEpoch
{
  double time = 0;                      ///< seconds, as in the shot
  std::size_t line = 0;                 ///< the shot's line in its source
  Vector3 measured_enu = Vector3::Zero();  ///< the shot's own target position (metres)
  Matrix3 measurement_covariance = Matrix3::Zero(); ///< of `measured_enu` (square metres)
  Vector6 state = Vector6::Zero();      ///< [e, n, u, ve, vn, vu]
  Matrix6 covariance = Matrix6::Zero(); ///< of `state`
  /// Normalised innovation squared of the shot under the model that explains it best (the one
  /// the gate tests; 0 at the first shot).
  double nis = 0;
  bool gated = false; ///< the shot failed the gate and did not update the estimate
  bool restarted = false; ///< the track (re)started at this shot
  /// Probability of the manoeuvring model at this shot (0 without it).
  double manoeuvre_probability = 0;

  [[nodiscard]] Vector3 position_enu() const { return state.head<3>(); }
  [[nodiscard]] Vector3 velocity_enu() const { return state.tail<3>(); }
  /// Horizontal speed (m/s) and its first-order 1-sigma.
  [[nodiscard]] double speed() const;
  [[nodiscard]] double speed_sigma() const;
  /// Course over ground, clockwise from north (degrees, [0, 360)), and its 1-sigma (degrees); NaN
  /// at zero speed.
  [[nodiscard]] double course() const;
  [[nodiscard]] double course_sigma() const;
};

struct Track
{
  std::vector<TrackEpoch> filtered; ///< the IMM filter, causal: what a live view shows
  std::vector<TrackEpoch> smoothed; ///< the IMM smoother over the whole track, for review
  std::size_t gated = 0;            ///< shots gated out
};

/// The chi-square quantile of `dof` degrees of freedom at `probability` (Wilson-Hilferty start,
/// refined by Newton's method on the regularised gamma function).
[[nodiscard]] double chi_square_quantile(double probability, int dof);

/// The track of the sightings (of one target, any order: they are sorted by time) in `frame`.
/// Throws tnav::Error when there are none or two share a time.
[[nodiscard]] Track track_target(std::span<const Sighting> sightings, const LocalFrame& frame,
  const TrackOptions& options = {});
/// The same with each sighting's own model (shot.hpp `shot_model`: the session's, calibrated,
/// with the reported sigmas), one per sighting, in place of `options.model`. Throws
/// std::invalid_argument when the sizes differ.
[[nodiscard]] Track track_target(std::span<const Sighting> sightings, std::span<const SensorModel> models,
  const LocalFrame& frame, const TrackOptions& options = {});

/// What of a shot's model is noise between the epochs of a track: the random part of each error
/// source; a source the model gives no random part (a bias of the set-up alone, as all of the
/// paper's are) counts its bias as noise, since the model says nothing of how it varies from shot
/// to shot and a filter that took it as exact would chase its errors. The paper's model gives
/// `TrackOptions::paper_as_random()`.
[[nodiscard]] SensorModel track_noise_model(const SensorModel& model);

/// The ENU position (in `frame`) of a sighting's target and its covariance, `track_noise_model`
/// of `model` propagated by target_covariance and rotated from the observer's ENU frame to `frame`.
struct EnuMeasurement
{
  Vector3 enu = Vector3::Zero();
  Matrix3 covariance = Matrix3::Zero();
};
[[nodiscard]] EnuMeasurement measure_in_frame(const Observation& observation, const LocalFrame& frame,
  const SensorModel& model);

} // namespace tnav
