#include <tnav/core/error.hpp>
#include <tnav/core/paper.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/time.hpp>
#include <tnav/core/track.hpp>

#include <GeographicLib/Math.hpp>
#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace tnav
{
namespace
{

/// Regularised lower incomplete gamma P(a, x): its series below a + 1, Lentz's continued fraction
/// of Q above (both converge fast there; Numerical Recipes 6.2).
double gamma_p(double a, double x)
{
  if (x <= 0)
  {
    return 0;
  }
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1)
  {
    double term = 1 / a;
    double sum = term;
    for (int n = 1; n < 1000 && std::abs(term) > std::abs(sum) * 1e-16; ++n)
    {
      term *= x / (a + n);
      sum += term;
    }
    return sum * std::exp(log_prefix);
  }
  constexpr double tiny = 1e-300;
  double b = x + 1 - a;
  double c = 1 / tiny;
  double d = 1 / b;
  double h = d;
  for (int i = 1; i < 1000; ++i)
  {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    d = std::abs(d) < tiny ? tiny : d;
    c = b + an / c;
    c = std::abs(c) < tiny ? tiny : c;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16)
    {
      break;
    }
  }
  return 1 - std::exp(log_prefix) * h;
}

Matrix6 transition(double dt)
{
  Matrix6 f = Matrix6::Identity();
  f.topRightCorner<3, 3>() = dt * Matrix3::Identity();
  return f;
}

Matrix6 process_noise(double dt, double q)
{
  Matrix6 out = Matrix6::Zero();
  out.topLeftCorner<3, 3>() = q * dt * dt * dt / 3 * Matrix3::Identity();
  out.topRightCorner<3, 3>() = q * dt * dt / 2 * Matrix3::Identity();
  out.bottomLeftCorner<3, 3>() = q * dt * dt / 2 * Matrix3::Identity();
  out.bottomRightCorner<3, 3>() = q * dt * Matrix3::Identity();
  return out;
}

} // namespace

SensorModel track_noise_model(const SensorModel& model)
{
  SensorModel m = model;
  for (ErrorSource* s : {&m.east, &m.north, &m.up, &m.heading, &m.pitch, &m.range.constant, &m.range.proportional})
  {
    if (s->sigma == 0)
    {
      s->sigma = s->bias;
    }
    s->bias = 0;
  }
  return m;
}

SensorModel TrackOptions::paper_as_random()
{
  SensorModel m;
  m.east.sigma = paper::position_error_m;
  m.north.sigma = paper::position_error_m;
  m.heading.sigma = paper::heading_error_deg;
  m.pitch.sigma = paper::pitch_error_deg;
  m.range.proportional.sigma = paper::range_scale_error;
  return m;
}

double TrackEpoch::speed() const
{
  return std::hypot(state[3], state[4]);
}

double TrackEpoch::speed_sigma() const
{
  const double s = speed();
  const Eigen::Matrix2d p = covariance.block<2, 2>(3, 3);
  if (s == 0)
  {
    // At rest the speed's distribution is Rayleigh-like; the 1-sigma of a component is the scale.
    return std::sqrt(p.trace() / 2);
  }
  const Eigen::Vector2d j(state[3] / s, state[4] / s);
  return std::sqrt(j.dot(p * j));
}

double TrackEpoch::course() const
{
  if (speed() == 0)
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  double c = GeographicLib::Math::atan2d(state[3], state[4]);
  c = c < 0 ? c + 360 : c;
  return c >= 360 ? 0 : c;
}

double TrackEpoch::course_sigma() const
{
  const double s2 = state[3] * state[3] + state[4] * state[4];
  if (s2 == 0)
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  // course = atan2(ve, vn): d/dve = vn / s^2, d/dvn = -ve / s^2 (radians).
  const Eigen::Vector2d j(state[4] / s2, -state[3] / s2);
  const Eigen::Matrix2d p = covariance.block<2, 2>(3, 3);
  return std::sqrt(j.dot(p * j)) / GeographicLib::Math::degree();
}

double chi_square_quantile(double probability, int dof)
{
  if (!(probability > 0 && probability < 1) || dof < 1)
  {
    throw Error(fmt::format("chi-square quantile: probability {} and degrees of freedom {} (expected (0, 1) and >= 1)",
      probability, dof));
  }
  const double k = dof;
  // Wilson-Hilferty: (x/k)^(1/3) is nearly normal with mean 1 - 2/(9k) and variance 2/(9k). The
  // normal quantile by bisection on erfc keeps this free of a table.
  double lo = -10;
  double hi = 10;
  for (int i = 0; i < 100; ++i)
  {
    const double mid = (lo + hi) / 2;
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < probability ? lo : hi) = mid;
  }
  const double z = (lo + hi) / 2;
  const double v = 2 / (9 * k);
  double x = std::max(1e-8, k * std::pow(1 - v + z * std::sqrt(v), 3));
  // Newton on P(k/2, x/2) = probability; the density is the derivative.
  for (int i = 0; i < 50; ++i)
  {
    const double f = gamma_p(k / 2, x / 2) - probability;
    const double density = std::exp((k / 2 - 1) * std::log(x) - x / 2 - k / 2 * std::log(2.0) - std::lgamma(k / 2));
    const double step = f / density;
    x = std::max(x / 2, x - step);
    if (std::abs(step) < 1e-12 * x)
    {
      break;
    }
  }
  return x;
}

EnuMeasurement measure_in_frame(const Observation& observation, const LocalFrame& frame, const SensorModel& model)
{
  const TargetFix fix = locate(observation);
  const Covariance3 local = target_covariance(observation, track_noise_model(model));
  // ENU at the observer -> ECEF -> ENU of the session frame.
  const Matrix3 r = frame.rotation().transpose() * enu_to_ecef_rotation(observation.observer);
  return {frame.enu_from_ecef(fix.ecef), r * local * r.transpose()};
}

Track track_target(std::span<const Sighting> sightings, const LocalFrame& frame, const TrackOptions& options)
{
  return track_target(sightings, {}, frame, options);
}

Track track_target(std::span<const Sighting> sightings, std::span<const SensorModel> models, const LocalFrame& frame,
  const TrackOptions& options)
{
  if (!models.empty() && models.size() != sightings.size())
  {
    throw std::invalid_argument("tnav::track_target: one model per sighting expected");
  }
  if (sightings.empty())
  {
    throw Error("track: no shots of the target");
  }
  std::vector<std::size_t> order(sightings.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return sightings[a].observation.time < sightings[b].observation.time;
  });
  for (std::size_t i = 1; i < order.size(); ++i)
  {
    const Sighting& a = sightings[order[i - 1]];
    const Sighting& b = sightings[order[i]];
    if (b.observation.time == a.observation.time)
    {
      throw Error(fmt::format("track of '{}': the shots of lines {} and {} have the same time {} (expected one shot "
                              "per instant)",
        b.name, a.line, b.line, format_time_iso8601(b.observation.time)));
    }
  }
  const double gate = chi_square_quantile(options.gate_probability, 3);
  Eigen::Matrix<double, 3, 6> h = Eigen::Matrix<double, 3, 6>::Zero();
  h.leftCols<3>() = Matrix3::Identity();

  Track track;
  std::vector<Vector6> predicted_state;
  std::vector<Matrix6> predicted_cov;
  std::vector<double> dts;
  int consecutive_gated = 0;
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    const Sighting& s = sightings[order[i]];
    const EnuMeasurement z =
      measure_in_frame(s.observation, frame, models.empty() ? options.model : models[order[i]]);
    TrackEpoch e;
    e.time = s.observation.time;
    e.line = s.line;
    e.measured_enu = z.enu;
    e.measurement_covariance = z.covariance;
    const bool restart = i == 0 || consecutive_gated >= options.max_consecutive_gated;
    if (restart)
    {
      e.state.head<3>() = z.enu;
      e.covariance.topLeftCorner<3, 3>() = z.covariance;
      e.covariance.bottomRightCorner<3, 3>() =
        options.initial_speed_sigma * options.initial_speed_sigma * Matrix3::Identity();
      e.restarted = true;
      consecutive_gated = 0;
      // No prediction links this epoch to the one before: the smoother starts afresh here.
      predicted_state.push_back(e.state);
      predicted_cov.push_back(e.covariance);
      dts.push_back(std::numeric_limits<double>::quiet_NaN());
    }
    else
    {
      const TrackEpoch& prev = track.filtered.back();
      const double dt = e.time - prev.time;
      const Matrix6 f = transition(dt);
      const Vector6 x = f * prev.state;
      Matrix6 p = f * prev.covariance * f.transpose() + process_noise(dt, options.acceleration_psd);
      p = (p + p.transpose()) / 2;
      predicted_state.push_back(x);
      predicted_cov.push_back(p);
      dts.push_back(dt);
      const Vector3 innovation = z.enu - x.head<3>();
      const Matrix3 s_cov = h * p * h.transpose() + z.covariance;
      const Eigen::LDLT<Matrix3> ldlt(s_cov);
      e.nis = innovation.dot(ldlt.solve(innovation));
      if (e.nis > gate)
      {
        e.gated = true;
        e.state = x;
        e.covariance = p;
        ++consecutive_gated;
        ++track.gated;
      }
      else
      {
        consecutive_gated = 0;
        const Eigen::Matrix<double, 6, 3> gain = p * h.transpose() * ldlt.solve(Matrix3::Identity());
        e.state = x + gain * innovation;
        // Joseph form: stays symmetric and positive definite.
        const Matrix6 ikh = Matrix6::Identity() - gain * h;
        e.covariance = ikh * p * ikh.transpose() + gain * z.covariance * gain.transpose();
        e.covariance = (e.covariance + e.covariance.transpose()) / 2;
      }
    }
    track.filtered.push_back(e);
  }

  // Rauch-Tung-Striebel, backwards from the last epoch; a restart cuts the track in independent
  // pieces.
  track.smoothed = track.filtered;
  for (std::size_t k = track.filtered.size() - 1; k-- > 0;)
  {
    if (std::isnan(dts[k + 1]))
    {
      continue; // epoch k+1 restarted: epoch k is the end of its piece
    }
    const TrackEpoch& fk = track.filtered[k];
    const Matrix6 f = transition(dts[k + 1]);
    const Matrix6 c = fk.covariance * f.transpose() * predicted_cov[k + 1].inverse();
    TrackEpoch& sk = track.smoothed[k];
    const TrackEpoch& sk1 = track.smoothed[k + 1];
    sk.state = fk.state + c * (sk1.state - predicted_state[k + 1]);
    sk.covariance = fk.covariance + c * (sk1.covariance - predicted_cov[k + 1]) * c.transpose();
    sk.covariance = (sk.covariance + sk.covariance.transpose()) / 2;
  }
  return track;
}

} // namespace tnav
