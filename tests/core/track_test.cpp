// Moving targets: the constant-velocity filter and smoother on simulated tracks against truth.

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/track.hpp>

#include <Eigen/Cholesky>
#include <GeographicLib/Math.hpp>
#include <gtest/gtest.h>

#include <functional>
#include <random>

namespace
{

using tnav::Vector3;
using tnav::Vector6;
using Math = GeographicLib::Math;

const tnav::Geodetic kObserver{45.0, 126.0, 200.0};

/// A shot of a target at `truth` (ENU from the observer, who is at the frame's origin), with the
/// random errors of `m` (by default the paper's model, taken as random) drawn from `rng`.
tnav::Sighting shoot(const Vector3& truth, double time, std::mt19937_64& rng, const tnav::LocalFrame& frame,
  const tnav::SensorModel& m = tnav::TrackOptions::paper_as_random())
{
  std::normal_distribution<double> z;
  tnav::Observation o;
  o.time = time;
  o.observer = frame.geodetic(Vector3(m.east.sigma * z(rng), m.north.sigma * z(rng), m.up.sigma * z(rng)));
  o.attitude.heading = Math::atan2d(truth.x(), truth.y()) + m.heading.sigma * z(rng);
  o.attitude.pitch = Math::atan2d(truth.z(), std::hypot(truth.x(), truth.y())) + m.pitch.sigma * z(rng);
  o.range = truth.norm() * (1 + m.range.proportional.sigma * z(rng));
  if (m.range.constant.sigma > 0)
  {
    o.range += m.range.constant.sigma * z(rng);
  }
  tnav::Sighting s;
  s.observation = o;
  s.name = "truck";
  s.line = static_cast<std::size_t>(time) + 2;
  return s;
}

struct Errors
{
  double raw = 0, filtered = 0, smoothed = 0; ///< RMS position errors (metres)
};

Errors errors_of(const tnav::Track& track, const std::vector<Vector3>& truth, std::size_t skip = 3)
{
  Errors e;
  std::size_t n = 0;
  for (std::size_t i = skip; i < truth.size(); ++i, ++n)
  {
    e.raw += (track.filtered[i].measured_enu - truth[i]).squaredNorm();
    e.filtered += (track.filtered[i].position_enu() - truth[i]).squaredNorm();
    e.smoothed += (track.smoothed[i].position_enu() - truth[i]).squaredNorm();
  }
  e.raw = std::sqrt(e.raw / n);
  e.filtered = std::sqrt(e.filtered / n);
  e.smoothed = std::sqrt(e.smoothed / n);
  return e;
}

struct Shots
{
  std::vector<tnav::Sighting> shots;
  std::vector<Vector3> position;
  std::vector<Vector3> velocity;
};

/// Shots at 1 Hz for `seconds` of a motion given by its position and velocity at t.
Shots simulate(const std::function<std::pair<Vector3, Vector3>(double)>& motion, int seconds, std::uint64_t seed)
{
  const tnav::LocalFrame frame(kObserver);
  std::mt19937_64 rng(seed);
  Shots run;
  for (int t = 0; t < seconds; ++t)
  {
    const auto [p, v] = motion(t);
    run.shots.push_back(shoot(p, 1000.0 + t, rng, frame));
    run.position.push_back(p);
    run.velocity.push_back(v);
  }
  return run;
}

TEST(Track, ChiSquareQuantiles)
{
  EXPECT_NEAR(tnav::chi_square_quantile(0.999, 3), 16.2662, 1e-4);
  EXPECT_NEAR(tnav::chi_square_quantile(0.95, 1), 3.84146, 1e-5);
  EXPECT_NEAR(tnav::chi_square_quantile(0.5, 6), 5.34812, 1e-5);
  EXPECT_NEAR(tnav::chi_square_quantile(0.005, 600), 514.529, 1e-2);
  EXPECT_THROW((void)tnav::chi_square_quantile(1.0, 3), tnav::Error);
}

TEST(Track, StraightLine)
{
  const auto motion = [](double t) {
    const Vector3 v(6, 3, 0);
    return std::pair<Vector3, Vector3>{Vector3(-300, 400, -2) + t * v, v};
  };
  const Shots run = simulate(motion, 60, 7);
  tnav::TrackOptions options;
  options.acceleration_psd = 0.05;
  const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver), options);
  ASSERT_EQ(track.filtered.size(), 60U);
  const Errors e = errors_of(track, run.position);
  EXPECT_LT(e.filtered, 0.7 * e.raw) << e.raw << " " << e.filtered;
  EXPECT_LT(e.smoothed, e.filtered);
  const tnav::TrackEpoch& last = track.filtered.back();
  EXPECT_NEAR(last.speed(), std::hypot(6, 3), 3 * last.speed_sigma());
  EXPECT_NEAR(last.course(), Math::atan2d(6.0, 3.0), 3 * last.course_sigma());
  EXPECT_LT(last.speed_sigma(), 0.5);
  EXPECT_EQ(track.gated, 0U);
  EXPECT_TRUE(track.filtered.front().restarted);
}

TEST(Track, Turning)
{
  // A circle of 120 m radius at 8 m/s (0.53 m/s^2 of centripetal acceleration), 400 m away.
  const auto motion = [](double t) {
    const double w = 8.0 / 120.0;
    const Vector3 c(200, 350, 0);
    return std::pair<Vector3, Vector3>{c + 120 * Vector3(std::cos(w * t), std::sin(w * t), 0),
      Vector3(-8 * std::sin(w * t), 8 * std::cos(w * t), 0)};
  };
  const Shots run = simulate(motion, 90, 11);
  const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver));
  const Errors e = errors_of(track, run.position);
  EXPECT_LT(e.filtered, e.raw) << e.raw << " " << e.filtered;
  EXPECT_LT(e.smoothed, e.filtered);
  double speed_error = 0;
  for (std::size_t i = 10; i < track.smoothed.size(); ++i)
  {
    speed_error = std::max(speed_error, std::abs(track.smoothed[i].speed() - 8));
  }
  EXPECT_LT(speed_error, 1.5);
}

TEST(Track, Stopping)
{
  // 10 m/s north, braking at 2 m/s^2 from t = 20 s, at rest from t = 25 s.
  const auto motion = [](double t) {
    const Vector3 p0(150, 300, 1);
    if (t < 20)
    {
      return std::pair<Vector3, Vector3>{p0 + Vector3(0, 10 * t, 0), Vector3(0, 10, 0)};
    }
    const double b = std::min(t - 20, 5.0);
    return std::pair<Vector3, Vector3>{p0 + Vector3(0, 200 + 10 * b - b * b, 0), Vector3(0, 10 - 2 * b, 0)};
  };
  const Shots run = simulate(motion, 60, 13);
  const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver));
  const Errors e = errors_of(track, run.position);
  EXPECT_LT(e.filtered, e.raw) << e.raw << " " << e.filtered;
  EXPECT_LT(e.smoothed, e.filtered);
  // At rest from t = 25 s: the smoothed speed stays near zero, within its own uncertainty.
  double mean_speed = 0;
  for (std::size_t i = 30; i < track.smoothed.size(); ++i)
  {
    mean_speed += track.smoothed[i].speed() / static_cast<double>(track.smoothed.size() - 30);
    EXPECT_LT(track.smoothed[i].speed(), 3 * track.smoothed[i].speed_sigma() + 0.1) << i;
  }
  EXPECT_LT(mean_speed, 0.6);
  EXPECT_GT(track.smoothed[10].speed(), 9);
}

TEST(Track, GatesAnOutlier)
{
  const auto motion = [](double t) {
    const Vector3 v(-4, 2, 0);
    return std::pair<Vector3, Vector3>{Vector3(300, 300, 0) + t * v, v};
  };
  Shots run = simulate(motion, 40, 17);
  run.shots[25].observation.range += 40; // the laser hit something behind the target
  const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver));
  EXPECT_TRUE(track.filtered[25].gated);
  // Under the model that explains it best: the manoeuvring model allows some 30 m of departure
  // from a straight line in a second (a manoeuvre starting), so the 40 m shot's NIS is 26 there.
  EXPECT_GT(track.filtered[25].nis, tnav::chi_square_quantile(0.999, 3));
  EXPECT_EQ(track.gated, 1U);
  EXPECT_LT((track.filtered[25].position_enu() - run.position[25]).norm(), 3.0);
}

TEST(Track, RestartsAfterRepeatedGating)
{
  const auto motion = [](double t) {
    // A jump of 300 m at t = 20: another target took the name.
    const Vector3 p = t < 20 ? Vector3(300, 300, 0) : Vector3(-200, 500, 0);
    return std::pair<Vector3, Vector3>{p, Vector3(0, 0, 0)};
  };
  const Shots run = simulate(motion, 40, 19);
  const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver));
  EXPECT_TRUE(track.filtered[23].restarted);
  EXPECT_LT((track.smoothed.back().position_enu() - run.position.back()).norm(), 2.0);
  EXPECT_LT((track.smoothed[10].position_enu() - run.position[10]).norm(), 2.0);
}

TEST(Track, NeesIsConsistent)
{
  // Truth drawn from the quiet model (white-noise acceleration) and the quiet model alone
  // (manoeuvre_psd 0: a Kalman filter and Rauch-Tung-Striebel smoother), so the normalised
  // estimation error squared of the 6-state averages 6: over 200 runs of 40 shots, each epoch's
  // mean is chi-square(1200)/200, within [5.35, 6.69] with 99 % probability. (With the
  // manoeuvring model beside it the mean is 5.45: the mixture owns to the small chance of a
  // manoeuvre; StraightRunsAndA3gTurnAreConsistent tests the two models together.)
  constexpr int kRuns = 200;
  constexpr int kShots = 40;
  tnav::TrackOptions options;
  options.manoeuvre_psd = 0;
  options.acceleration_psd = 0.5;
  options.initial_speed_sigma = 5;
  options.gate_probability = 0.999999;
  const tnav::LocalFrame frame(kObserver);
  std::vector<double> nees(kShots, 0.0);
  std::vector<double> nees_smoothed(kShots, 0.0);
  std::mt19937_64 rng(23);
  std::normal_distribution<double> z;
  for (int r = 0; r < kRuns; ++r)
  {
    Vector6 x;
    x << 300, 400, 0, 5 * z(rng), 5 * z(rng), 5 * z(rng);
    std::vector<tnav::Sighting> shots;
    std::vector<Vector6> truth;
    for (int k = 0; k < kShots; ++k)
    {
      if (k > 0)
      {
        // Exact discretisation of the white-noise acceleration over 1 s.
        const double q = options.acceleration_psd;
        for (int axis = 0; axis < 3; ++axis)
        {
          const double a = z(rng);
          const double b = z(rng);
          // Cholesky factor of q [[1/3, 1/2], [1/2, 1]].
          const double dp = std::sqrt(q / 3) * a;
          const double dv = std::sqrt(q) * (std::sqrt(3.0) / 2 * a + 0.5 * b);
          x[axis] += x[axis + 3] + dp;
          x[axis + 3] += dv;
        }
      }
      truth.push_back(x);
      shots.push_back(shoot(x.head<3>(), 100.0 + k, rng, frame));
    }
    const tnav::Track track = tnav::track_target(shots, frame, options);
    for (int k = 0; k < kShots; ++k)
    {
      const Vector6 ef = track.filtered[k].state - truth[k];
      const Vector6 es = track.smoothed[k].state - truth[k];
      nees[k] += ef.dot(track.filtered[k].covariance.ldlt().solve(ef)) / kRuns;
      nees_smoothed[k] += es.dot(track.smoothed[k].covariance.ldlt().solve(es)) / kRuns;
    }
  }
  const double low = tnav::chi_square_quantile(0.005, 6 * kRuns) / kRuns;
  const double high = tnav::chi_square_quantile(0.995, 6 * kRuns) / kRuns;
  int outside = 0;
  int outside_smoothed = 0;
  double mean = 0;
  for (int k = 0; k < kShots; ++k)
  {
    outside += nees[k] < low || nees[k] > high;
    outside_smoothed += nees_smoothed[k] < low || nees_smoothed[k] > high;
    mean += nees[k] / kShots;
  }
  EXPECT_NEAR(mean, 6.0, 0.3);
  EXPECT_LE(outside, 3) << "epochs outside [" << low << ", " << high << "]";
  EXPECT_LE(outside_smoothed, 3);
}

TEST(Track, RefusesNoShotsAndTwoAtOneTime)
{
  EXPECT_THROW((void)tnav::track_target({}, tnav::LocalFrame(kObserver)), tnav::Error);
  const auto motion = [](double) { return std::pair<Vector3, Vector3>{Vector3(100, 100, 0), Vector3(0, 0, 0)}; };
  Shots run = simulate(motion, 3, 1);
  run.shots[2].observation.time = run.shots[1].observation.time;
  EXPECT_THROW((void)tnav::track_target(run.shots, tnav::LocalFrame(kObserver)), tnav::Error);
}

} // namespace
