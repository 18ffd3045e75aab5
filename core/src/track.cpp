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
#include <array>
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

using Vector9 = Eigen::Matrix<double, 9, 1>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;
using Observe = Eigen::Matrix<double, 3, 9>;

/// The models of the IMM, over [position, velocity, acceleration].
enum class Dynamics
{
  quiet,      ///< constant velocity, white-noise acceleration; the acceleration is no state of it
  manoeuvring ///< constant acceleration, white-noise jerk
};

Matrix9 transition(Dynamics m, double dt)
{
  Matrix9 f = Matrix9::Identity();
  f.block<3, 3>(0, 3) = dt * Matrix3::Identity();
  if (m == Dynamics::manoeuvring)
  {
    f.block<3, 3>(0, 6) = dt * dt / 2 * Matrix3::Identity();
    f.block<3, 3>(3, 6) = dt * Matrix3::Identity();
  }
  else
  {
    f.block<3, 3>(6, 6).setZero(); // quiet: no acceleration ...
  }
  return f;
}

Matrix9 process_noise(Dynamics m, double dt, const TrackOptions& o)
{
  Matrix9 out = Matrix9::Zero();
  const Matrix3 i3 = Matrix3::Identity();
  if (m == Dynamics::quiet)
  {
    const double q = o.acceleration_psd;
    out.block<3, 3>(0, 0) = q * dt * dt * dt / 3 * i3;
    out.block<3, 3>(0, 3) = q * dt * dt / 2 * i3;
    out.block<3, 3>(3, 0) = q * dt * dt / 2 * i3;
    out.block<3, 3>(3, 3) = q * dt * i3;
    // ... and no state of it: a placeholder, uncorrelated and never observed, whose variance keeps
    // the predicted covariance invertible for the smoother (the manoeuvring model never takes
    // it in: as_seen_by).
    out.block<3, 3>(6, 6) = o.manoeuvre_acceleration_sigma * o.manoeuvre_acceleration_sigma * i3;
    return out;
  }
  const double q = o.manoeuvre_psd;
  const double d2 = dt * dt;
  const double d3 = d2 * dt;
  const double d4 = d3 * dt;
  const double d5 = d4 * dt;
  const double blocks[3][3] = {{d5 / 20, d4 / 8, d3 / 6}, {d4 / 8, d3 / 3, d2 / 2}, {d3 / 6, d2 / 2, dt}};
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      out.block<3, 3>(3 * r, 3 * c) = q * blocks[r][c] * i3;
    }
  }
  return out;
}

/// The probability of going from model i to model j over dt: a two-state Markov chain in
/// continuous time with rates 1 / quiet_duration and 1 / manoeuvre_duration.
Eigen::Matrix2d switching(double dt, const TrackOptions& o)
{
  const double to_manoeuvre = 1 / o.quiet_duration;
  const double to_quiet = 1 / o.manoeuvre_duration;
  const double rate = to_manoeuvre + to_quiet;
  const double settled = 1 - std::exp(-rate * dt);
  Eigen::Matrix2d p;
  p(0, 1) = to_manoeuvre / rate * settled;
  p(0, 0) = 1 - p(0, 1);
  p(1, 0) = to_quiet / rate * settled;
  p(1, 1) = 1 - p(1, 0);
  return p;
}

Matrix9 symmetric(const Matrix9& p)
{
  return (p + p.transpose()) / 2;
}

/// One model's estimate at an epoch.
struct ModelEstimate
{
  Vector9 x = Vector9::Zero();
  Matrix9 p = Matrix9::Zero();
};

/// The mixture of the models' estimates under weights w (moment matched).
ModelEstimate combine(std::span<const ModelEstimate> e, std::span<const double> w)
{
  ModelEstimate out;
  for (std::size_t i = 0; i < e.size(); ++i)
  {
    out.x += w[i] * e[i].x;
  }
  for (std::size_t i = 0; i < e.size(); ++i)
  {
    const Vector9 d = e[i].x - out.x;
    out.p += w[i] * (e[i].p + d * d.transpose());
  }
  out.p = symmetric(out.p);
  return out;
}

/// The models' estimates as the model `to` takes them in. The quiet model has no acceleration: the
/// manoeuvring model takes the quiet model's position and velocity with its own acceleration,
/// its variance widened by `sigma`^2 per axis (the acceleration a manoeuvre may start with) and
/// uncorrelated with the rest. So a manoeuvre that the quiet model absorbed at first, when the
/// shots are poor, keeps what the manoeuvring model learnt of it, and a manoeuvre may start at
/// any shot.
std::array<ModelEstimate, 2> as_seen_by(const std::array<ModelEstimate, 2>& m, Dynamics to, double sigma)
{
  std::array<ModelEstimate, 2> out = m;
  if (to == Dynamics::manoeuvring)
  {
    out[0].x.tail<3>() = m[1].x.tail<3>();
    out[0].p.block<6, 3>(0, 6).setZero();
    out[0].p.block<3, 6>(6, 0).setZero();
    out[0].p.block<3, 3>(6, 6) = m[1].p.block<3, 3>(6, 6) + sigma * sigma * Matrix3::Identity();
  }
  return out;
}

/// What the filter keeps of an epoch for the smoother.
struct FilterEpoch
{
  std::array<ModelEstimate, 2> model{};
  std::array<double, 2> probability{};
  double dt = std::numeric_limits<double>::quiet_NaN(); ///< since the epoch before; NaN at a restart
};

void set_output(TrackEpoch& e, const std::array<ModelEstimate, 2>& m, const std::array<double, 2>& mu, int models)
{
  const ModelEstimate c = combine(std::span(m.data(), static_cast<std::size_t>(models)),
    std::span(mu.data(), static_cast<std::size_t>(models)));
  e.state = c.x.head<6>();
  e.covariance = c.p.topLeftCorner<6, 6>();
  e.manoeuvre_probability = models == 2 ? mu[1] : 0.0;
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
  if (!(options.acceleration_psd >= 0) || !(options.manoeuvre_psd >= 0) ||
      !(options.manoeuvre_acceleration_sigma > 0) || !(options.quiet_duration > 0) ||
      !(options.manoeuvre_duration > 0) || !(options.initial_speed_sigma > 0))
  {
    throw Error("track: the options' spectral densities must be >= 0, the acceleration and speed sigmas and the "
                "durations > 0");
  }
  const double gate = chi_square_quantile(options.gate_probability, 3);
  const int model_count = options.manoeuvre_psd > 0 ? 2 : 1;
  constexpr std::array<Dynamics, 2> kDynamics{Dynamics::quiet, Dynamics::manoeuvring};
  Observe h = Observe::Zero();
  h.leftCols<3>() = Matrix3::Identity();
  const double a0 = options.manoeuvre_acceleration_sigma;
  const double v0 = options.initial_speed_sigma;

  Track track;
  std::vector<FilterEpoch> kept;
  kept.reserve(order.size());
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
    FilterEpoch k;
    const bool restart = i == 0 || consecutive_gated >= options.max_consecutive_gated;
    if (restart)
    {
      ModelEstimate start;
      start.x.head<3>() = z.enu;
      start.p.topLeftCorner<3, 3>() = z.covariance;
      start.p.block<3, 3>(3, 3) = v0 * v0 * Matrix3::Identity();
      start.p.block<3, 3>(6, 6) = a0 * a0 * Matrix3::Identity();
      k.model = {start, start};
      // The chain's stationary probabilities: as often manoeuvring as its durations say.
      k.probability = model_count == 2
        ? std::array<double, 2>{options.quiet_duration / (options.quiet_duration + options.manoeuvre_duration),
            options.manoeuvre_duration / (options.quiet_duration + options.manoeuvre_duration)}
        : std::array<double, 2>{1.0, 0.0};
      e.restarted = true;
      consecutive_gated = 0;
    }
    else
    {
      const FilterEpoch& prev = kept.back();
      k.dt = e.time - track.filtered.back().time;
      const Eigen::Matrix2d pi = model_count == 2 ? switching(k.dt, options) : Eigen::Matrix2d::Identity();
      std::array<double, 2> predicted{};
      std::array<ModelEstimate, 2> prediction{};
      std::array<double, 2> nis{};
      std::array<double, 2> log_likelihood{};
      std::array<Eigen::Matrix<double, 9, 3>, 2> gain{};
      std::array<Vector3, 2> innovation{};
      e.nis = std::numeric_limits<double>::infinity();
      for (int j = 0; j < model_count; ++j)
      {
        // Mixing: model j's start is the mixture of every model's estimate, weighted by the
        // probability that the target was in it given that it is in j now.
        std::array<double, 2> w{};
        for (int m = 0; m < model_count; ++m)
        {
          w[m] = pi(m, j) * prev.probability[m];
          predicted[j] += w[m];
        }
        for (int m = 0; m < model_count; ++m)
        {
          w[m] = predicted[j] > 0 ? w[m] / predicted[j] : (m == j ? 1.0 : 0.0);
        }
        const std::array<ModelEstimate, 2> sources = as_seen_by(prev.model, kDynamics[j], a0);
        const ModelEstimate start = combine(std::span(sources.data(), static_cast<std::size_t>(model_count)),
          std::span(w.data(), static_cast<std::size_t>(model_count)));
        const Matrix9 f = transition(kDynamics[j], k.dt);
        prediction[j].x = f * start.x;
        prediction[j].p = symmetric(f * start.p * f.transpose() + process_noise(kDynamics[j], k.dt, options));
        innovation[j] = z.enu - h * prediction[j].x;
        const Matrix3 s_cov = h * prediction[j].p * h.transpose() + z.covariance;
        const Eigen::LDLT<Matrix3> ldlt(s_cov);
        nis[j] = innovation[j].dot(ldlt.solve(innovation[j]));
        log_likelihood[j] = -0.5 * (nis[j] + ldlt.vectorD().array().log().sum());
        gain[j] = prediction[j].p * h.transpose() * ldlt.solve(Matrix3::Identity());
        e.nis = std::min(e.nis, nis[j]);
      }
      if (e.nis > gate)
      {
        // No model explains the shot: the epoch is the prediction.
        e.gated = true;
        k.model = prediction;
        k.probability = predicted;
        ++consecutive_gated;
        ++track.gated;
      }
      else
      {
        consecutive_gated = 0;
        const double best = *std::max_element(log_likelihood.begin(), log_likelihood.begin() + model_count);
        double total = 0;
        for (int j = 0; j < model_count; ++j)
        {
          // Joseph form: stays symmetric and positive definite.
          const Matrix9 ikh = Matrix9::Identity() - gain[j] * h;
          k.model[j].x = prediction[j].x + gain[j] * innovation[j];
          k.model[j].p =
            symmetric(ikh * prediction[j].p * ikh.transpose() + gain[j] * z.covariance * gain[j].transpose());
          k.probability[j] = predicted[j] * std::exp(log_likelihood[j] - best);
          total += k.probability[j];
        }
        for (int j = 0; j < model_count; ++j)
        {
          k.probability[j] /= total;
        }
      }
    }
    set_output(e, k.model, k.probability, model_count);
    track.filtered.push_back(e);
    kept.push_back(k);
  }

  // The smoother, backwards from the last epoch (Kim's fixed-interval smoother for switching
  // models: a Rauch-Tung-Striebel step for every pair of models, weighted by the smoothed
  // probabilities of the pair); a restart cuts the track in independent pieces. With one model
  // it is the Rauch-Tung-Striebel smoother.
  track.smoothed = track.filtered;
  std::array<ModelEstimate, 2> later = kept.back().model;
  std::array<double, 2> later_probability = kept.back().probability;
  for (std::size_t n = kept.size() - 1; n-- > 0;)
  {
    const FilterEpoch& fk = kept[n];
    if (std::isnan(kept[n + 1].dt))
    {
      // Epoch n+1 restarted: epoch n is the end of its piece.
      later = fk.model;
      later_probability = fk.probability;
      continue;
    }
    const double dt = kept[n + 1].dt;
    const Eigen::Matrix2d pi = model_count == 2 ? switching(dt, options) : Eigen::Matrix2d::Identity();
    // joint(i, j): the probability of model i at n and j at n+1 given every shot.
    Eigen::Matrix2d joint = Eigen::Matrix2d::Zero();
    std::array<double, 2> probability{};
    for (int j = 0; j < model_count; ++j)
    {
      double predicted = 0;
      for (int i = 0; i < model_count; ++i)
      {
        predicted += pi(i, j) * fk.probability[i];
      }
      for (int i = 0; i < model_count; ++i)
      {
        joint(i, j) = predicted > 0 ? pi(i, j) * fk.probability[i] * later_probability[j] / predicted : 0.0;
        probability[i] += joint(i, j);
      }
    }
    std::array<ModelEstimate, 2> smoothed{};
    const std::array<std::array<ModelEstimate, 2>, 2> seen{
      as_seen_by(fk.model, Dynamics::quiet, a0), as_seen_by(fk.model, Dynamics::manoeuvring, a0)};
    for (int i = 0; i < model_count; ++i)
    {
      std::array<ModelEstimate, 2> pair{};
      std::array<double, 2> w{};
      for (int j = 0; j < model_count; ++j)
      {
        // Model i's estimate at n as model j takes it in (as the filter mixed it), predicted by j.
        const ModelEstimate& from = seen[j][i];
        const Matrix9 f = transition(kDynamics[j], dt);
        const Vector9 x = f * from.x;
        const Matrix9 p = symmetric(f * from.p * f.transpose() + process_noise(kDynamics[j], dt, options));
        // C = P F^T P-^-1; P- is positive definite (the quiet model's acceleration has its sigma).
        const Matrix9 c = p.ldlt().solve(f * from.p).transpose();
        pair[j].x = from.x + c * (later[j].x - x);
        pair[j].p = symmetric(from.p + c * (later[j].p - p) * c.transpose());
        w[j] = probability[i] > 0 ? joint(i, j) / probability[i] : (j == i ? 1.0 : 0.0);
      }
      smoothed[i] = combine(std::span(pair.data(), static_cast<std::size_t>(model_count)),
        std::span(w.data(), static_cast<std::size_t>(model_count)));
      if (probability[i] <= 0)
      {
        smoothed[i] = fk.model[i];
      }
    }
    set_output(track.smoothed[n], smoothed, probability, model_count);
    later = smoothed;
    later_probability = probability;
  }
  return track;
}

} // namespace tnav
