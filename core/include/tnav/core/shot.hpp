#pragma once
/// @file
/// The one derivation of a stored shot: which observation and which sensor model hold for it,
/// and from those its position, covariance and figures, alone or against another shot. Every
/// figure tnav prints or writes for a target (the import and recompute of the project file,
/// `targets`, `measure` and `measure --all`, the survey shell, the viewer, the snapshot's
/// ellipsoids, the tracks and every export) comes from these functions, or from rows storage
/// wrote with them (docs/developer-guide.md, "Where a target's figures come from").
///
/// The rules, in one place:
/// - A shot of a calibrated session is corrected with the session's active calibration
///   (`tnav::apply`) and its figures are under the calibration's calibrated model (the model
///   after the calibration removed the biases it estimated); a shot of an uncalibrated session, or
///   a raw view of a calibrated one, keeps its raw observation and the session's model as
///   imported.
/// - A tracked calibration (`Calibration::track`, `calibrate --method track`) holds at the shot's
///   time: its heading and pitch bias there correct the shot, and their 1-sigma there are the
///   heading and pitch bias of the shot's model.
/// - A set-up with a calibration of its own (`Calibration::stations`, `calibrate --per-station`)
///   holds for that set-up's shots: its corrections, and its 1-sigmas as the biases of their
///   model; the shots of the other set-ups keep the session's.
/// - The 1-sigmas a device stream reported for the shot (GST position, PASHR attitude) replace
///   the random parts of that model for that shot (`sensor_model_for`).
/// - Two shots of one session (one observer set-up) share the systematic parts of the model; two
///   shots from one observer fix (within 1 mm) share the observer position's random error too;
///   shots of two sessions share nothing.

#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/shot_sigma.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>

#include <optional>
#include <vector>

namespace tnav
{

/// What holds for every shot of one session: the model it was imported with and, when it has an
/// active calibration, that calibration and the model after it.
struct SessionModels
{
  SensorModel imported = SensorModel::paper();
  std::optional<Calibration> calibration;
  /// The model after `calibration` (`calibrated_model` of calibrate.hpp); none: `imported` holds
  /// after the calibration as well (a calibration stored without one).
  std::optional<SensorModel> calibrated;
};

/// A shot as every front-end uses it: the observation its target is positioned from and the model
/// its figures are under.
struct DerivedShot
{
  Observation corrected; ///< the raw observation, with the active calibration applied when calibrated
  SensorModel model;     ///< the model that holds for this shot
};

/// True when a shot of this session is corrected: it has an active calibration and `raw` is not
/// asked for.
[[nodiscard]] bool shot_is_calibrated(const SessionModels& session, bool raw);

/// The observation a shot from `station` (the set-up; 0 when not known) is positioned from: `raw`
/// corrected by the active calibration (that set-up's own, when it has one) when `calibrated`, the
/// raw one otherwise.
[[nodiscard]] Observation corrected_observation(
  const SessionModels& session, const Observation& raw, bool calibrated, std::int64_t station);

/// The model a shot taken at `time` from `station` has its figures under: the calibrated model
/// when `calibrated` (the imported one without; with a tracked calibration, its heading and pitch
/// bias the track's 1-sigma at `time`; for a set-up with a calibration of its own, that one's
/// 1-sigmas), with the reported 1-sigmas in place of its random parts.
[[nodiscard]] SensorModel shot_model(
  const SessionModels& session, const ShotSigma& reported, bool calibrated, double time, std::int64_t station);

/// True when the model of `shot_model` depends on the shot's time or set-up: `calibrated` with a
/// tracked calibration or one with set-ups of its own.
[[nodiscard]] bool shot_model_varies(const SessionModels& session, bool calibrated);

/// Both of the above.
[[nodiscard]] DerivedShot derive_shot(const Observation& raw, const ShotSigma& reported, const SessionModels& session,
  bool calibrated, std::int64_t station);

/// The shot's target (WGS84, ECEF, ENU at the observer).
[[nodiscard]] TargetFix shot_fix(const DerivedShot& shot);
/// The covariance of the shot's target in the observer's ENU frame (square metres).
[[nodiscard]] Covariance3 shot_covariance(const DerivedShot& shot);
/// CE90, LE90 and SEP50 of the shot's target.
[[nodiscard]] TargetFigures shot_figures(const DerivedShot& shot);

/// What a pair's covariance needs of one shot, computed once per shot (the all-pairs table uses
/// it for every pair a shot is in).
struct ShotTerms
{
  TargetJacobian jacobian;
  ErrorVector systematic;   ///< variances of the systematic parts
  ErrorVector random;       ///< variances of the random parts
  Covariance3 own;          ///< J R J^T: the random errors
  Covariance3 own_attitude; ///< the same without the observer position's part
  Covariance3 total;        ///< J (S + R) J^T: the shot alone
  Vector3 observer_ecef;
  std::int64_t setup = 0;   ///< the session (observer set-up) the shot belongs to
};

[[nodiscard]] ShotTerms shot_terms(const DerivedShot& shot, std::int64_t setup);

/// Two observers closer than this are one fix (metres).
inline constexpr double kSameFixMetres = 1e-3;

/// Both shot from one observer fix: their corrected observers within kSameFixMetres.
[[nodiscard]] bool same_fix(const ShotTerms& a, const ShotTerms& b);


/// An error that a target's estimate may share with another's: the systematic errors of one
/// observer set-up, or the random position error of one observer fix, and the gain that carries it
/// into the estimate's error (ECEF metres per unit of each error parameter of uncertainty.hpp).
struct SharedError
{
  std::int64_t setup = 0;
  bool fix = false;                        ///< one fix's random position error; else the set-up's systematic errors
  Vector3 observer_ecef = Vector3::Zero(); ///< fix: where the observer stood (two within 1 mm are one fix)
  TargetJacobian gain = TargetJacobian::Zero();
  ErrorVector variance = ErrorVector::Zero();
};

/// A target's estimate as the covariance of a pair needs it: its own covariance and the errors in
/// it that another estimate may share. One shot: its Jacobian carries its set-up's systematic
/// errors and its fix's random position error. An adjusted static target (adjust.hpp): each set-up's
/// systematic errors and each used shot's fix, through the adjustment's gain. A moving one: its
/// latest shot's systematic errors, which move the whole track.
struct EstimateErrors
{
  Covariance3 covariance_ecef = Covariance3::Zero();
  std::vector<SharedError> shared;
};

/// The errors of one shot's target.
[[nodiscard]] EstimateErrors shot_errors(const ShotTerms& shot);

/// Covariance of the difference (b - a) of two estimates, in the ENU frame `at` (at a's
/// position): their covariances less what they share, an error of one set-up (or one fix) taken
/// with a's variances in both (one error has one variance; a's model says it).
[[nodiscard]] Covariance3 difference_covariance(const EstimateErrors& a, const EstimateErrors& b, const LocalFrame& at);

/// 1-sigma of the measures from the estimate at `from` (`a`) to the one at `to` (`b`).
[[nodiscard]] InverseUncertainty measure_uncertainty(
  const Geodetic& from, const EstimateErrors& a, const Geodetic& to, const EstimateErrors& b);

/// The same for two shots' targets (shots of one set-up share the systematic parts of a's model,
/// and from one fix the observer's random position error; shots of two set-ups are independent).
[[nodiscard]] InverseUncertainty measure_uncertainty(const Geodetic& from, const DerivedShot& a, std::int64_t setup_a,
  const Geodetic& to, const DerivedShot& b, std::int64_t setup_b);

} // namespace tnav
