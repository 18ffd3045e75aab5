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

// Fast targets: vehicles and aircraft, straight and turning, against truth.

constexpr double kG = 9.80665;

/// A sensor model of random parts only: `degrees` on heading and pitch, `metres` on each
/// coordinate of the observer's position and on the range.
tnav::SensorModel random_model(double degrees, double metres)
{
  tnav::SensorModel m;
  m.heading.sigma = degrees;
  m.pitch.sigma = degrees;
  m.east.sigma = metres;
  m.north.sigma = metres;
  m.up.sigma = metres;
  m.range.constant.sigma = metres;
  return m;
}

/// Level flight from `start` on `course` (degrees from north) at `speed`, then from `turn_start`
/// a coordinated turn (constant speed) of `turn_g` g to the left.
struct Flight
{
  Vector3 start = Vector3::Zero();
  double course = 90;
  double speed = 150;
  double turn_start = 1e9;
  double turn_g = 0;

  [[nodiscard]] std::pair<Vector3, Vector3> operator()(double t) const
  {
    const double c0 = course * Math::degree();
    const auto velocity = [&](double c) { return Vector3(speed * std::sin(c), speed * std::cos(c), 0); };
    if (t <= turn_start || turn_g == 0)
    {
      return {start + t * velocity(c0), velocity(c0)};
    }
    const Vector3 p0 = start + turn_start * velocity(c0);
    const double w = -turn_g * kG / speed; // course rate (rad/s), to the left
    const double c = c0 + w * (t - turn_start);
    const Vector3 p = p0 + speed / w * Vector3(std::cos(c0) - std::cos(c), std::sin(c) - std::sin(c0), 0);
    return {p, velocity(c)};
  }
};

/// Shots at 1 Hz of `motion` plus, when `psd` > 0, a random motion of white-noise acceleration
/// of that spectral density (what the quiet model allows: the jitter of a real vehicle), with
/// the random errors of `noise`.
Shots simulate_with(const std::function<std::pair<Vector3, Vector3>(double)>& motion, int seconds, double psd,
  const tnav::SensorModel& noise, std::uint64_t seed)
{
  const tnav::LocalFrame frame(kObserver);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z;
  Vector6 jitter = Vector6::Zero();
  Shots run;
  for (int t = 0; t < seconds; ++t)
  {
    if (t > 0 && psd > 0)
    {
      for (int axis = 0; axis < 3; ++axis)
      {
        // Exact discretisation over 1 s: the Cholesky factor of psd [[1/3, 1/2], [1/2, 1]].
        const double a = z(rng);
        const double b = z(rng);
        jitter[axis] += jitter[axis + 3] + std::sqrt(psd / 3) * a;
        jitter[axis + 3] += std::sqrt(psd) * (std::sqrt(3.0) / 2 * a + 0.5 * b);
      }
    }
    const auto [p, v] = motion(t);
    const Vector3 position = p + jitter.head<3>();
    run.shots.push_back(shoot(position, 5000.0 + t, rng, frame, noise));
    run.position.push_back(position);
    run.velocity.push_back(v + jitter.tail<3>());
  }
  return run;
}

tnav::TrackOptions options_for(const tnav::SensorModel& noise)
{
  tnav::TrackOptions options;
  options.model = noise;
  return options;
}

/// The normalised estimation error squared of an epoch's position.
double position_nees(const tnav::TrackEpoch& e, const Vector3& truth)
{
  const Vector3 d = e.position_enu() - truth;
  return d.dot(e.covariance.topLeftCorner<3, 3>().ldlt().solve(d));
}

TEST(Track, AircraftAt150MetresASecondThroughA2gTurn)
{
  // 150 m/s east at 300 m above the observer, 1 to 3 km away; straight for 30 s, then a 2 g turn
  // to the left (radius 1147 m) for 30 s. Two noises: the paper's errors taken as random (at 2 km:
  // 7 m across the line of sight, 3 m along it), and random parts of 0.01 deg and 2 cm (0.35 m
  // and 2 cm). Before the manoeuvring model, 9 of 12 such shots were gated and the smoothed
  // speed was 0.
  const Flight flight{Vector3(-2500, 500, 300), 90, 150, 30, 2};
  const std::vector<tnav::SensorModel> noises{tnav::TrackOptions::paper_as_random(), random_model(0.01, 0.02)};
  for (std::size_t n = 0; n < noises.size(); ++n)
  {
    double worst = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed)
    {
      const Shots run = simulate_with(flight, 60, 0, noises[n], 100 * n + seed);
      const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver), options_for(noises[n]));
      EXPECT_EQ(track.gated, 0U) << "noise " << n << " seed " << seed;
      for (std::size_t i = 0; i < track.filtered.size(); ++i)
      {
        EXPECT_EQ(track.filtered[i].restarted, i == 0) << i;
      }
      for (std::size_t i = 5; i < track.smoothed.size(); ++i)
      {
        const tnav::TrackEpoch& e = track.smoothed[i];
        const double error = std::abs(e.speed() - 150);
        worst = std::max(worst, error);
        // The last epoch has no later shot to smooth it: with the paper's errors its speed, a
        // filtered one in the turn, is held to its own 3 sigma (about 15 m/s there).
        const bool last_of_poor_shots = n == 0 && i + 1 == track.smoothed.size();
        EXPECT_LT(error, last_of_poor_shots ? 3 * e.speed_sigma() : 0.05 * 150)
          << "noise " << n << " seed " << seed << " shot " << i;
      }
      // The turn is seen: the course at the last shot (29 s into the turn) is 217 deg left of east.
      const double course_error =
        std::remainder(track.smoothed.back().course() - (90 - 2 * kG / 150 * 29 / Math::degree()), 360.0);
      EXPECT_LT(std::abs(course_error), 3 * track.smoothed.back().course_sigma() + 0.5);
    }
    std::printf("noise %zu: worst smoothed speed error after 5 shots %.2f m/s\n", n, worst);
  }
}

TEST(Track, TheQuietModelAloneLosesAFastTarget)
{
  // The control of the test above: the filter tnav had before (the quiet model alone, 20 m/s of
  // initial velocity sigma) gates the 150 m/s aircraft's shots and restarts.
  const Flight flight{Vector3(-2500, 500, 300), 90, 150, 30, 2};
  const tnav::SensorModel noise = random_model(0.01, 0.02);
  tnav::TrackOptions options = options_for(noise);
  options.manoeuvre_psd = 0;
  options.initial_speed_sigma = 20;
  const Shots run = simulate_with(flight, 60, 0, noise, 101);
  const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver), options);
  EXPECT_TRUE(track.filtered[1].gated);
  EXPECT_GT(track.gated, 20U);
  std::printf("quiet model alone: %zu of %zu shots gated\n", track.gated, track.filtered.size());
}

struct Consistency
{
  std::size_t shots = 0, gated = 0, restarts = 0;
  double mean_nees = 0;         ///< of the smoothed positions, over every run and epoch
  int epochs_outside = 0;       ///< epochs whose mean over the runs is outside the 99 % band
  double low = 0, high = 0;     ///< the band
  double worst_epoch_low = 1e9, worst_epoch_high = 0;
};

Consistency consistency(const std::function<std::pair<Vector3, Vector3>(double)>& motion, int seconds,
  const tnav::SensorModel& noise, int runs, std::uint64_t seed)
{
  Consistency c;
  const tnav::TrackOptions options = options_for(noise);
  std::vector<double> nees(static_cast<std::size_t>(seconds), 0.0);
  for (int r = 0; r < runs; ++r)
  {
    const Shots run = simulate_with(motion, seconds, options.acceleration_psd, noise, seed + static_cast<std::uint64_t>(r));
    const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver), options);
    c.shots += track.filtered.size();
    c.gated += track.gated;
    for (std::size_t i = 0; i < track.smoothed.size(); ++i)
    {
      c.restarts += i > 0 && track.filtered[i].restarted;
      nees[i] += position_nees(track.smoothed[i], run.position[i]) / runs;
    }
  }
  c.low = tnav::chi_square_quantile(0.005, 3 * runs) / runs;
  c.high = tnav::chi_square_quantile(0.995, 3 * runs) / runs;
  for (double n : nees)
  {
    c.mean_nees += n / seconds;
    c.epochs_outside += n < c.low || n > c.high;
    c.worst_epoch_low = std::min(c.worst_epoch_low, n);
    c.worst_epoch_high = std::max(c.worst_epoch_high, n);
  }
  return c;
}

TEST(Track, StraightRunsAndA3gTurnAreConsistent)
{
  // Straight runs at 5, 50 and 300 m/s and a 3 g turn at 150 m/s, each with the quiet model's
  // jitter (white-noise acceleration of 1 m^2/s^3), 200 runs of 40 shots: no shot gated within
  // the noise, and the smoothed positions' NEES (3 degrees of freedom) averages 3 over the runs,
  // inside the 99 % chi-square band at nearly every epoch.
  struct Case
  {
    const char* name;
    Flight flight;
  };
  const std::vector<Case> cases{{"5 m/s", Flight{Vector3(-300, 400, 0), 60, 5}},
    {"50 m/s", Flight{Vector3(-1000, 1500, 20), 90, 50}},
    {"300 m/s", Flight{Vector3(-6000, 2500, 1000), 90, 300}},
    {"3 g turn at 150 m/s", Flight{Vector3(-2500, 1500, 500), 90, 150, 10, 3}}};
  const std::vector<tnav::SensorModel> noises{tnav::TrackOptions::paper_as_random(), random_model(0.01, 0.02)};
  for (std::size_t n = 0; n < noises.size(); ++n)
  {
    for (const Case& k : cases)
    {
      const Consistency c = consistency(k.flight, 40, noises[n], 200, 1000 * n + 7);
      std::printf("noise %zu, %s: %zu of %zu shots gated, %zu restarts, smoothed position NEES %.3f "
                  "(epochs %.2f to %.2f, %d outside [%.2f, %.2f])\n",
        n, k.name, c.gated, c.shots, c.restarts, c.mean_nees, c.worst_epoch_low, c.worst_epoch_high,
        c.epochs_outside, c.low, c.high);
      // A good shot fails a 99.9 % gate under the model that explains it best far less than once
      // in a thousand.
      EXPECT_LE(c.gated, c.shots / 1000) << k.name;
      EXPECT_EQ(c.restarts, 0U) << k.name;
      EXPECT_LT(c.mean_nees, c.high) << k.name; // never overconfident
      if (n == 1)
      {
        // Good shots tell the models apart: consistent at (nearly) every epoch.
        EXPECT_GT(c.mean_nees, c.low) << k.name;
        EXPECT_LE(c.epochs_outside, 4) << k.name;
      }
      else
      {
        // Shots of 10 to 20 m at 3 to 6 km hardly tell a 300 m/s straight run or a turn from the
        // other model, and the mixture keeps both in its covariance: conservative, by at most a
        // third.
        EXPECT_GT(c.mean_nees, 2.0) << k.name;
      }
    }
  }
}

TEST(Track, GatesABlunderOfAnotherTarget)
{
  // 1 m of noise on every axis; at 150 m/s, straight for 30 s and then a 3 g turn. A shot of
  // another target 50 m away (50 times the noise), once on the straight and once in the turn, in
  // a different direction each seed, is gated and leaves the track where it was.
  const tnav::SensorModel noise = random_model(0, 1);
  const Flight flight{Vector3(-3000, 1000, 300), 90, 150, 30, 3};
  for (std::uint64_t seed = 1; seed <= 8; ++seed)
  {
    Shots run = simulate_with(flight, 50, 0, noise, seed);
    const tnav::LocalFrame frame(kObserver);
    std::mt19937_64 rng(seed + 77);
    for (const int blunder : {20, 40})
    {
      const double a = (45.0 * static_cast<double>(seed) + blunder) * Math::degree();
      const Vector3 other = run.position[blunder] + 50 * Vector3(std::sin(a), std::cos(a), 0);
      run.shots[static_cast<std::size_t>(blunder)] = shoot(other, 5000.0 + blunder, rng, frame, noise);
    }
    const tnav::Track track = tnav::track_target(run.shots, frame, options_for(noise));
    EXPECT_EQ(track.gated, 2U) << "seed " << seed;
    for (const std::size_t blunder : {20U, 40U})
    {
      EXPECT_TRUE(track.filtered[blunder].gated) << "seed " << seed << " shot " << blunder;
      EXPECT_GT(track.filtered[blunder].nis, 16.27);
      EXPECT_LT((track.smoothed[blunder].position_enu() - run.position[blunder]).norm(), 5.0);
    }
  }
}

TEST(Track, StandingTargetHasSpeedNearZero)
{
  // A mast 500 m away, shot once a second for 60 s with the paper's errors taken as random: the
  // smoothed speed stays within 3 sigma of 0 (its sigma honest: not below the error it has).
  const auto still = [](double) { return std::pair<Vector3, Vector3>{Vector3(300, 400, 5), Vector3::Zero()}; };
  std::size_t epochs = 0;
  std::size_t beyond = 0;
  double velocity_nees = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed)
  {
    const Shots run = simulate_with(still, 60, 0, tnav::TrackOptions::paper_as_random(), seed);
    const tnav::Track track = tnav::track_target(run.shots, tnav::LocalFrame(kObserver));
    EXPECT_EQ(track.gated, 0U);
    for (std::size_t i = 5; i < track.smoothed.size(); ++i)
    {
      const tnav::TrackEpoch& e = track.smoothed[i];
      ++epochs;
      beyond += e.speed() > 3 * e.speed_sigma();
      const Vector3 v = e.velocity_enu();
      velocity_nees += v.dot(e.covariance.bottomRightCorner<3, 3>().ldlt().solve(v));
    }
  }
  velocity_nees /= static_cast<double>(epochs);
  std::printf("standing: %zu of %zu smoothed speeds beyond 3 sigma, velocity NEES %.3f\n", beyond, epochs, velocity_nees);
  EXPECT_LE(beyond, epochs / 100);
  EXPECT_LT(velocity_nees, 3.5); // not overconfident
}

} // namespace
