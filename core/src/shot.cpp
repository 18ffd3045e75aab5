#include <tnav/core/shot.hpp>

#include <tnav/core/geodesy.hpp>

namespace tnav
{

bool shot_is_calibrated(const SessionModels& session, bool raw)
{
  return session.calibration.has_value() && !raw;
}

Observation corrected_observation(const SessionModels& session, const Observation& raw, bool calibrated)
{
  return calibrated && session.calibration ? apply(*session.calibration, raw) : raw;
}

bool shot_model_varies(const SessionModels& session, bool calibrated)
{
  return calibrated && session.calibration && !session.calibration->track.empty();
}

SensorModel shot_model(const SessionModels& session, const ShotSigma& reported, bool calibrated, double time)
{
  SensorModel base = calibrated && session.calibrated ? *session.calibrated : session.imported;
  if (shot_model_varies(session, calibrated))
  {
    const BiasEstimate e = bias_estimate_at(session.calibration->track, time);
    base.heading.bias = e.heading_sigma_deg;
    base.pitch.bias = e.pitch_sigma_deg;
  }
  return sensor_model_for(reported, base);
}

DerivedShot derive_shot(const Observation& raw, const ShotSigma& reported, const SessionModels& session, bool calibrated)
{
  return {corrected_observation(session, raw, calibrated), shot_model(session, reported, calibrated, raw.time)};
}

TargetFix shot_fix(const DerivedShot& shot)
{
  return locate(shot.corrected);
}

Covariance3 shot_covariance(const DerivedShot& shot)
{
  return target_covariance(shot.corrected, shot.model);
}

TargetFigures shot_figures(const DerivedShot& shot)
{
  return target_figures(shot_covariance(shot));
}

ShotTerms shot_terms(const DerivedShot& shot, std::int64_t setup)
{
  ShotTerms t;
  t.jacobian = target_jacobian(shot.corrected);
  t.systematic = systematic_variances(shot.model);
  t.random = random_variances(shot.model);
  ErrorVector attitude = t.random;
  attitude.head<3>().setZero();
  t.own = t.jacobian * t.random.asDiagonal() * t.jacobian.transpose();
  t.own_attitude = t.jacobian * attitude.asDiagonal() * t.jacobian.transpose();
  t.total = t.jacobian * (t.systematic + t.random).asDiagonal() * t.jacobian.transpose();
  t.observer_ecef = to_ecef(shot.corrected.observer);
  t.setup = setup;
  return t;
}

bool same_fix(const ShotTerms& a, const ShotTerms& b)
{
  constexpr double kSameFix = 1e-3; // metres
  return a.setup == b.setup && (a.observer_ecef - b.observer_ecef).norm() < kSameFix;
}

Covariance3 difference_covariance(const ShotTerms& a, const ShotTerms& b)
{
  if (a.setup != b.setup)
  {
    return a.total + b.total;
  }
  const TargetJacobian dj = b.jacobian - a.jacobian;
  if (same_fix(a, b))
  {
    // One observer position for both shots: its random error is common to the two as well.
    ErrorVector shared = a.systematic;
    shared.head<3>() += a.random.head<3>();
    return dj * shared.asDiagonal() * dj.transpose() + a.own_attitude + b.own_attitude;
  }
  return dj * a.systematic.asDiagonal() * dj.transpose() + a.own + b.own;
}

InverseUncertainty measure_uncertainty(const Geodetic& from, const ShotTerms& a, const Geodetic& to, const ShotTerms& b)
{
  return inverse_uncertainty(LocalFrame(from).enu(to), difference_covariance(a, b));
}

InverseUncertainty measure_uncertainty(const Geodetic& from, const DerivedShot& a, std::int64_t setup_a,
  const Geodetic& to, const DerivedShot& b, std::int64_t setup_b)
{
  return measure_uncertainty(from, shot_terms(a, setup_a), to, shot_terms(b, setup_b));
}

} // namespace tnav
