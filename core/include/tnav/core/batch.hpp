#pragma once
/// @file
/// The batch kernel: observation -> target (geodetic, ECEF, ENU) and its 3x3 ENU covariance for
/// many observations at once, structure of arrays in and out, vectorised with Highway's SIMD sines
/// and arc tangents and dispatched at run time to the best instruction set of the CPU.
///
/// Method (the same in the SIMD kernel and in the scalar fallback):
/// - degree-exact sines and cosines: the angle is reduced exactly to [-45, 45] degrees about a
///   multiple of 90, so multiples of 90 give exact 0 and 1, as GeographicLib's `Math::sincosd`;
/// - the observer's ECEF position and ENU rotation in closed form (docs/method.md section 2), the line of
///   sight `d [cos p sin H, cos p cos H, sin p]`, target ECEF = observer ECEF + R * los;
/// - ECEF -> geodetic by Bowring's iteration on the parametric latitude, started from the
///   geocentric guess `tan beta = z / ((1 - f) p)` and run exactly twice: over heights from
///   -1000 km to +10000 km the second step is within 1e-12 m of the converged latitude (its error
///   goes roughly as the cube of the previous one: 1e-2 m after one step at 1000 km), so a fixed
///   count is exact and branch-free. The height is `(p - a cos beta) cos phi + (z - b sin beta)
///   sin phi`, insensitive to first order to the error of beta.
///
/// Accuracy: within 1e-8 m of GeographicLib (`LocalCartesian::Reverse`, `Geocentric::Reverse`) for
/// observers anywhere (poles, antimeridian), heights -100 m .. 10 km, any heading, pitch in
/// [-90, 90] and ranges up to 50 km (tests/core/batch_test.cpp); the SIMD kernel and the scalar
/// fallback agree to the same bound. Not bit-identical to the one-observation `locate`.
///
/// Domain and NaN: a non-finite input field (NaN or infinite) gives NaN in every output field of
/// that observation and nothing else; no validation is done (call `validate` on untrusted input).
/// Angles of any finite size are reduced exactly. The observer should not be within a few
/// kilometres of the Earth's centre.
///
/// Thread safety: the functions are reentrant; distinct calls may run concurrently.

#include <tnav/core/positioning.hpp>
#include <tnav/core/uncertainty.hpp>

#include <span>
#include <string>

namespace tnav
{

/// Observations as columns (structure of arrays), all of one size. Degrees and metres as in
/// `Observation`; `time` and `roll` are not needed by positioning.
struct ObservationColumns
{
  std::span<const double> lat;     ///< observer latitude (degrees)
  std::span<const double> lon;     ///< observer longitude (degrees)
  std::span<const double> h;       ///< observer height above the ellipsoid (metres)
  std::span<const double> heading; ///< boresight azimuth, clockwise from north (degrees)
  std::span<const double> pitch;   ///< boresight elevation (degrees), [-90, 90]
  std::span<const double> range;   ///< laser slant range (metres)

  [[nodiscard]] std::size_t size() const noexcept { return lat.size(); }
};

/// Targets as columns, all of the size of the observations.
struct TargetColumns
{
  std::span<double> lat;    ///< degrees, [-90, 90]
  std::span<double> lon;    ///< degrees, [-180, 180]
  std::span<double> h;      ///< metres above the ellipsoid
  std::span<double> ecef_x; ///< metres
  std::span<double> ecef_y; ///< metres
  std::span<double> ecef_z; ///< metres
  std::span<double> east;   ///< target from observer in the observer's ENU frame (metres)
  std::span<double> north;  ///< metres
  std::span<double> up;     ///< metres
};

/// The six distinct entries of each symmetric 3x3 ENU covariance (square metres), as columns.
struct CovarianceColumns
{
  std::span<double> ee;
  std::span<double> en;
  std::span<double> eu;
  std::span<double> nn;
  std::span<double> nu;
  std::span<double> uu;
};

/// The target of every observation. Throws std::invalid_argument when a column's size differs
/// from `in.lat`'s.
void locate(const ObservationColumns& in, const TargetColumns& out, BatchOptions options = {});

/// The target of every observation and its covariance, in one pass: `cov` equals
/// `target_covariance(observation, model)` of uncertainty.hpp to a relative 1e-12. Throws
/// std::invalid_argument when a column's size differs from `in.lat`'s.
void locate(const ObservationColumns& in, const TargetColumns& out, const SensorModel& model,
  const CovarianceColumns& cov, BatchOptions options = {});

/// The covariance alone (needs heading, pitch and range; the observer columns may be empty).
/// Throws std::invalid_argument when a column's size differs from `in.range`'s.
void target_covariance(
  const ObservationColumns& in, const SensorModel& model, const CovarianceColumns& cov, BatchOptions options = {});

/// Uncertainty figures as columns, all of the size of the covariances (metres).
struct FigureColumns
{
  std::span<double> ce90;
  std::span<double> le90;
  std::span<double> sep50;
};

/// CE90, LE90 and SEP50 of each covariance, as `target_figures` (uncertainty.hpp) computes them,
/// split across threads as the batch path is (about 5 microseconds a covariance on one thread).
/// A covariance with a non-finite entry gives NaN figures. Throws std::invalid_argument when a
/// column's size differs from `cov.ee`'s.
void accuracy_figures(const CovarianceColumns& cov, const FigureColumns& out, BatchOptions options = {});

/// The instruction set the SIMD kernel runs on here (Highway's name: "AVX3" is AVX-512, then
/// "AVX2", "SSE4", "SSSE3", "EMU128" for portable scalar code).
[[nodiscard]] std::string simd_target_name();

} // namespace tnav
