#include <tnav/core/shot.hpp>

#include <tnav/core/calibrate.hpp>
#include <tnav/core/geodesy.hpp>

namespace tnav
{

bool shot_is_calibrated(const SessionModels& session, bool raw)
{
  return session.calibration.has_value() && !raw;
}

Observation corrected_observation(
  const SessionModels& session, const Observation& raw, bool calibrated, std::int64_t station)
{
  return calibrated && session.calibration ? apply(*session.calibration, raw, station) : raw;
}

bool shot_model_varies(const SessionModels& session, bool calibrated)
{
  return calibrated && session.calibration && (!session.calibration->track.empty() || !session.calibration->stations.empty());
}

SensorModel shot_model(
  const SessionModels& session, const ShotSigma& reported, bool calibrated, double time, std::int64_t station)
{
  SensorModel base = calibrated && session.calibrated ? *session.calibrated : session.imported;
  if (calibrated && session.calibration)
  {
    if (const StationCalibration* own = session.calibration->station_calibration(station))
    {
      return sensor_model_for(reported, calibrated_model(base, *own));
    }
  }
  if (calibrated && session.calibration && !session.calibration->track.empty())
  {
    const BiasEstimate e = bias_estimate_at(session.calibration->track, time);
    base.heading.bias = e.heading_sigma_deg;
    base.pitch.bias = e.pitch_sigma_deg;
  }
  return sensor_model_for(reported, base);
}

DerivedShot derive_shot(
  const Observation& raw, const ShotSigma& reported, const SessionModels& session, bool calibrated, std::int64_t station)
{
  return {corrected_observation(session, raw, calibrated, station),
    shot_model(session, reported, calibrated, raw.time, station)};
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
  return a.setup == b.setup && (a.observer_ecef - b.observer_ecef).norm() < kSameFixMetres;
}

EstimateErrors shot_errors(const ShotTerms& t)
{
  const Matrix3 r = enu_to_ecef_rotation(to_geodetic(t.observer_ecef));
  EstimateErrors e;
  e.covariance_ecef = r * t.total * r.transpose();
  SharedError systematic;
  systematic.setup = t.setup;
  systematic.gain = r * t.jacobian;
  systematic.variance = t.systematic;
  e.shared.push_back(systematic);
  if (t.random.head<3>().sum() > 0)
  {
    SharedError fix;
    fix.setup = t.setup;
    fix.fix = true;
    fix.observer_ecef = t.observer_ecef;
    fix.gain.leftCols<3>() = systematic.gain.leftCols<3>();
    fix.variance.head<3>() = t.random.head<3>();
    e.shared.push_back(fix);
  }
  return e;
}

Covariance3 difference_covariance(const EstimateErrors& a, const EstimateErrors& b, const LocalFrame& at)
{
  Matrix3 cross = Matrix3::Zero(); // E[e_a e_b^T]
  Matrix3 as_a = Matrix3::Zero();  // b's part of an error it shares with a, under a's variances rather than its own
  for (const SharedError& x : a.shared)
  {
    for (const SharedError& y : b.shared)
    {
      if (x.setup == y.setup && x.fix == y.fix && (!x.fix || (x.observer_ecef - y.observer_ecef).norm() < kSameFixMetres))
      {
        cross += x.gain * x.variance.asDiagonal() * y.gain.transpose();
        as_a += y.gain * (x.variance - y.variance).asDiagonal() * y.gain.transpose();
      }
    }
  }
  const Matrix3& r = at.rotation();
  const Matrix3 ecef = a.covariance_ecef + b.covariance_ecef + as_a - cross - cross.transpose();
  Covariance3 out = r.transpose() * ecef * r;
  return 0.5 * (out + out.transpose());
}

InverseUncertainty measure_uncertainty(
  const Geodetic& from, const EstimateErrors& a, const Geodetic& to, const EstimateErrors& b)
{
  const LocalFrame frame(from);
  return inverse_uncertainty(frame.enu(to), difference_covariance(a, b, frame));
}

InverseUncertainty measure_uncertainty(const Geodetic& from, const DerivedShot& a, std::int64_t setup_a,
  const Geodetic& to, const DerivedShot& b, std::int64_t setup_b)
{
  return measure_uncertainty(from, shot_errors(shot_terms(a, setup_a)), to, shot_errors(shot_terms(b, setup_b)));
}

} // namespace tnav
