#pragma once
/// @file
/// Moving targets: the shots of one named target over time form a track. A constant-velocity
/// Kalman filter in the session's ENU frame estimates position and velocity at every shot, with
/// the measurement covariance of each shot from the uncertainty model (the random part of the
/// sensor model: the systematic part is shared by all shots of a set-up, so it moves the whole
/// track and is not noise between epochs); a Rauch-Tung-Striebel smoother gives the estimates for
/// review; speed and course come with their 1-sigma; a shot whose innovation fails a chi-square
/// gate is kept out of the estimate and flagged.
///
/// Model: state [e, n, u, ve, vn, vu] (metres, metres per second); between shots the velocity
/// takes a white-noise acceleration of spectral density `acceleration_psd` on each axis, so
/// `Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]`. The first shot starts the track at its
/// measured position with a velocity of 1-sigma `initial_speed_sigma` per axis.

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
  /// White-noise acceleration spectral density per axis (m^2/s^3): about the square of the
  /// accelerations expected over a second; 1 suits a vehicle that turns and stops.
  double acceleration_psd = 1.0;
  /// 1-sigma of each velocity component at the first shot (m/s).
  double initial_speed_sigma = 20.0;
  /// A shot whose normalised innovation squared exceeds the chi-square quantile of 3 degrees of
  /// freedom at this probability is gated out. 0.999 gives 16.27.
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
  double nis = 0;     ///< normalised innovation squared of the shot (0 at the first shot)
  bool gated = false; ///< the shot failed the gate and did not update the estimate
  bool restarted = false; ///< the track (re)started at this shot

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
  std::vector<TrackEpoch> filtered; ///< the Kalman filter, causal: what a live view shows
  std::vector<TrackEpoch> smoothed; ///< the RTS smoother over the whole track, for review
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
