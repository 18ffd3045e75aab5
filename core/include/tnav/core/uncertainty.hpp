#pragma once
/// @file
/// How good a target is: a sensor model, first-order propagation of its errors to a 3x3 ENU
/// covariance, and the figures surveyors quote (1-sigma ellipsoid, CEP50, CE90, LE90, SEP).

#include <tnav/core/calibration.hpp>
#include <tnav/core/types.hpp>

#include <cmath>
#include <span>

namespace tnav
{

/// One error source of the sensor model, both parts as 1-sigma values in the source's unit.
struct ErrorSource
{
  /// The systematic part: constant over one observer set-up, shared by all its shots, and what a
  /// calibration against reference points can remove.
  double bias = 0;
  /// The random part: independent from shot to shot.
  double sigma = 0;

  /// Total variance of one shot.
  [[nodiscard]] double variance() const { return bias * bias + sigma * sigma; }
};

/// The laser's range error: a constant part (metres) and a part proportional to the range (e.g.
/// 0.15 % of range), the way range finders are specified. The two are independent, so their
/// variances add: `sigma_d^2 = constant^2 + (proportional * d)^2`, for the systematic and for the
/// random part.
struct RangeError
{
  ErrorSource constant;     ///< metres
  ErrorSource proportional; ///< dimensionless (0.0015 is 0.15 % of range)

  /// Total 1-sigma range error of one shot at `range` metres.
  [[nodiscard]] double sigma_at(double range) const
  {
    return std::sqrt(constant.variance() + proportional.variance() * range * range);
  }
};

/// The errors of the observer's GNSS/INS and laser, 1-sigma.
struct SensorModel
{
  ErrorSource east;    ///< observer position, metres
  ErrorSource north;   ///< observer position, metres
  ErrorSource up;      ///< observer position, metres
  ErrorSource heading; ///< degrees
  ErrorSource pitch;   ///< degrees
  RangeError range;

  /// The paper's figures (docs/method.md section 5): observer position 0.2 m east and north, heading
  /// 0.2 deg, pitch 0.1 deg, laser linearity 0.15 % of range, all systematic (the paper treats them
  /// as fixed errors of one set-up); no vertical position error and no random part are stated.
  [[nodiscard]] static SensorModel paper();
};

/// A 3x3 covariance in the ENU frame (square metres).
using Covariance3 = Matrix3;

/// The error parameters of one shot, in this order: observer east, north, up (metres), heading,
/// pitch (radians), range constant part (metres), range proportional part (dimensionless).
inline constexpr int kErrorParameters = 7;
using ErrorVector = Eigen::Matrix<double, kErrorParameters, 1>;
using TargetJacobian = Eigen::Matrix<double, 3, kErrorParameters>;

/// Variances of the error parameters (radians for the angles): the systematic parts.
[[nodiscard]] ErrorVector systematic_variances(const SensorModel& model);
/// Variances of the error parameters: the random parts.
[[nodiscard]] ErrorVector random_variances(const SensorModel& model);

/// The Jacobian of the target's ENU position with respect to the error parameters of an
/// observation: identity for the position, docs/method.md section 4 for heading, pitch and range (the
/// proportional column is the range column times the range).
[[nodiscard]] TargetJacobian target_jacobian(const Observation& observation);

/// First-order covariance `J Sigma J^T` of the target of one observation, in the observer's ENU
/// frame. Both parts of every source count.
[[nodiscard]] Covariance3 target_covariance(const Observation& observation, const SensorModel& model);

/// The covariance of the difference between two shots' targets is in shot.hpp
/// (`difference_covariance` of two `ShotTerms`), with the rules of which errors two shots share.

/// The 1-sigma error ellipsoid: semi-axes (metres, largest first) and their unit directions in ENU
/// (columns, same order).
struct ErrorEllipsoid
{
  Vector3 semi_axes = Vector3::Zero();
  Matrix3 axes_enu = Matrix3::Identity();
};

/// The figures derived from a covariance. Circular figures use the horizontal (east, north) part,
/// linear ones the vertical, spherical ones all three; all are exact for a Gaussian error (not the
/// usual circular-normal approximations): a closed form over the smallest axis, a trapezoid rule
/// (geometrically convergent, nodes doubled until converged) over the azimuth of the other two,
/// and Halley's method, to a relative 1e-9 for any ratio of the variances, zero ones included
/// (tests/core/uncertainty_test.cpp). About 2 microseconds a figure.
struct Accuracy
{
  ErrorEllipsoid ellipsoid;
  double cep50 = 0; ///< horizontal radius holding 50 % of the error (metres)
  double ce90 = 0;  ///< horizontal radius holding 90 %
  double le90 = 0;  ///< vertical half-interval holding 90 % (1.6449 sigma_up)
  double sep50 = 0; ///< spherical radius holding 50 %
  double sep90 = 0; ///< spherical radius holding 90 %
};

[[nodiscard]] Accuracy accuracy(const Covariance3& enu);

/// The three figures a project stores for a target (metres): CE90, LE90 and SEP50, as `accuracy`
/// computes them, without the ellipsoid's axes and the other two radii.
struct TargetFigures
{
  double ce90 = 0;
  double le90 = 0;
  double sep50 = 0;
};

[[nodiscard]] TargetFigures target_figures(const Covariance3& enu);

/// Radius of the circle (dimension 2) or sphere (dimension 3) holding `probability` of a zero-mean
/// Gaussian error with the given variances along its principal axes.
[[nodiscard]] double radius_holding(std::span<const double> variances, double probability);

} // namespace tnav

namespace tnav
{

/// 1-sigma uncertainty of the derived measures between two points, from the covariance of their
/// ENU difference vector (first order).
struct InverseUncertainty
{
  double slant_range = 0;       ///< metres
  double horizontal_range = 0;  ///< metres
  double height_difference = 0; ///< metres
  double azimuth = 0;           ///< degrees
  double elevation = 0;         ///< degrees
};

/// `delta_enu` is the vector from the first point to the second in the first point's ENU frame,
/// `covariance` that of its error. Angles whose geometry is undefined (coincident points, or a
/// vertical line for the azimuth) get NaN.
[[nodiscard]] InverseUncertainty inverse_uncertainty(const Vector3& delta_enu, const Covariance3& covariance);

} // namespace tnav
