#pragma once
/// @file
/// Calibration without known points (`calibrate --method self`, docs/method.md "Self-calibration"):
/// the unit's heading and pitch bias, and optionally its range scale, found from static targets
/// shot from two or more stations. A target shot from two stations at different places disagrees
/// with itself unless the attitude errors are removed: the baseline between the stations, known
/// from the GNSS, is the reference.
///
/// One Gauss-Newton least-squares adjustment of every shot (heading, pitch and range each) of the
/// targets seen from at least two stations, and of the sightings of reference points when there
/// are any (a reference point is a target whose position has a prior: its known coordinates, with
/// their 1-sigma). The unknowns are the heading and pitch bias, the range scale when asked, the
/// horizontal observer offset when asked (only with reference points), with `offset_up` each
/// station's height offset (against the first station's without reference points, where the
/// common one is invisible; every station's with them), and the position of every target.
/// The observations' covariance is the sensor model's random parts per shot (the observer
/// position's random part carried into heading, pitch and range) with a resolution floor, and the
/// systematic parts that are not estimated as nuisance parameters with their prior: the range's
/// (when the scale is not estimated) and the GNSS's, common to every station. The normal equations
/// are reduced to the global unknowns by the Schur complement of the targets' 3 x 3 blocks, so the
/// cost is linear in the number of shots.
///
/// What the adjustment cannot see: a GNSS error common to every station moves the whole survey,
/// targets and stations together, and leaves every shot as it was; without a known point it is
/// not estimated, and it stays in every target's uncertainty (its nuisance parameter keeps its
/// prior). A horizontal GNSS error that differs between stations looks like a heading bias (or a
/// range scale) over the baseline, which is why per-station horizontal offsets are not among the
/// unknowns; a height error that differs between stations is seen (it lifts every target seen
/// from a station alike, where a pitch bias lifts each by its distance), and `offset_up` finds it.

#include <tnav/core/calibrate.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tnav
{

/// One shot of a static target or of a reference point, and the station it was taken from.
struct SelfShot
{
  Observation observation; ///< as measured
  std::string name;        ///< the target's or reference point's label
  std::int64_t station = 0; ///< the observer set-up (storage's stations; any key that tells them apart)
  std::size_t line = 0;    ///< where the shot came from (0 if unknown), for messages
};

/// A target as the self-calibration adjusted it.
struct SelfTarget
{
  std::string name;
  Geodetic position;
  /// ENU at `position` (square metres), scaled as the parameters are; holds the GNSS error common
  /// to every station.
  Covariance3 covariance = Covariance3::Zero();
  std::size_t shots = 0;
  std::size_t stations = 0;
  bool reference = false; ///< a reference point (its position has a prior)
};

/// The result: the calibration as every method reports it, the adjusted targets, and what it
/// could not see.
struct SelfCalibration
{
  /// method self; residuals one per shot used, in the order given. With `offset_up` and several
  /// stations, `parameters` gains `offset_up_m_station_N` for each station N but the first (or
  /// every station but the first beside `offset_up_m` with reference points), and
  /// `result.calibration.stations` holds every station's own calibration.
  CalibrationResult result;
  std::vector<SelfTarget> targets;
  /// Names of the targets left out: shot from one station only (they say nothing of the unit).
  std::vector<std::string> single_station;
  std::size_t stations = 0;
  std::size_t reference_points = 0;
  /// One sentence on the GNSS error common to every station: invisible without a known point,
  /// kept in the targets' figures (with reference points: how they tie it).
  std::string unobservable;
};

/// Self-calibrates from `shots` (target shots and reference sightings; those named like one of
/// `references` are its sightings). Throws ParseError with the reason when the geometry cannot
/// separate an unknown: fewer than two stations, no target shot from two stations, stations that
/// stand at one horizontal place, the horizontal observer offset asked for without a reference
/// point (a common offset is invisible, a relative one is a heading bias in disguise), or a rank or
/// condition defect of the reduced normal equations (naming the unknowns involved).
[[nodiscard]] SelfCalibration self_calibrate(std::span<const SelfShot> shots, std::span<const ReferencePoint> references,
  Unknowns unknowns, const SensorModel& model);

} // namespace tnav
