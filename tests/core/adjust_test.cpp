// A static target adjusted from all its shots (adjust.hpp) against the truth of simulated surveys:
// one station, two stations 90 deg apart, a blunder, a target that moved; the estimate's
// covariance against the scatter of its errors over many seeds (NEES and CE90 coverage).

#include <tnav/core/adjust.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/named_target.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/random.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/track.hpp>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace
{

using tnav::Geodetic;
using tnav::Observation;
using tnav::SensorModel;
using tnav::Vector3;

constexpr double kDeg = std::numbers::pi / 180.0;

// The paper's systematic errors with a random part of 0.01 deg and 2 cm.
SensorModel survey_model()
{
  SensorModel m = SensorModel::paper();
  m.east.sigma = 0.02;
  m.north.sigma = 0.02;
  m.heading.sigma = 0.01;
  m.pitch.sigma = 0.01;
  m.range.constant.sigma = 0.02;
  return m;
}

struct Station
{
  Geodetic position;
  // This set-up's systematic errors, drawn once.
  double east = 0, north = 0, up = 0, heading = 0, pitch = 0, scale = 0;
};

struct Shots
{
  std::vector<Vector3> ecef;
  std::vector<tnav::ShotTerms> terms;
  std::vector<double> single_ce90;
};

const Geodetic kTruth{36.0, 127.0, 80.0};

Geodetic offset(const Geodetic& from, double east, double north, double up)
{
  const tnav::LocalFrame frame(from);
  return tnav::to_geodetic(frame.ecef_from_enu(Vector3(east, north, up)));
}

Station draw_station(const Geodetic& at, const SensorModel& m, tnav::NormalGenerator& g)
{
  Station s;
  s.position = at;
  s.east = m.east.bias * g();
  s.north = m.north.bias * g();
  s.up = m.up.bias * g();
  s.heading = m.heading.bias * g();
  s.pitch = m.pitch.bias * g();
  s.scale = m.range.proportional.bias * g();
  return s;
}

// A shot of `target` from `s`: the observation as the unit measures it, with the set-up's
// systematic errors and the shot's random ones.
Observation shoot(const Station& s, const Geodetic& target, const SensorModel& m, tnav::NormalGenerator& g, double time)
{
  const tnav::Inverse truth = tnav::inverse(s.position, target);
  Observation o;
  o.time = time;
  o.observer = offset(s.position, s.east + m.east.sigma * g(), s.north + m.north.sigma * g(), s.up + m.up.sigma * g());
  o.attitude.heading = truth.azimuth + s.heading + m.heading.sigma * g();
  o.attitude.pitch = truth.elevation + s.pitch + m.pitch.sigma * g();
  o.range = truth.slant_range * (1 + s.scale) + m.range.constant.sigma * g();
  return o;
}

void add(Shots& shots, const Observation& o, const SensorModel& m, std::int64_t setup)
{
  tnav::SessionModels session;
  session.imported = m;
  const tnav::DerivedShot shot = tnav::derive_shot(o, tnav::ShotSigma{}, session, false, 0);
  shots.ecef.push_back(tnav::shot_fix(shot).ecef);
  shots.terms.push_back(tnav::shot_terms(shot, setup));
  shots.single_ce90.push_back(tnav::shot_figures(shot).ce90);
}

// Five shots from each of two stations 90 deg apart (bearings 0 and 90 deg to the target, 300 m).
Shots two_stations(std::uint64_t seed, const SensorModel& m)
{
  tnav::NormalGenerator g(seed);
  const Station a = draw_station(offset(kTruth, 0, -300, -20), m, g);
  const Station b = draw_station(offset(kTruth, -300, 0, -10), m, g);
  Shots shots;
  for (int k = 0; k < 5; ++k)
  {
    add(shots, shoot(a, kTruth, m, g, k), m, 1);
    add(shots, shoot(b, kTruth, m, g, 100 + k), m, 2);
  }
  return shots;
}

double horizontal_error(const tnav::StaticAdjustment& adj)
{
  const tnav::LocalFrame frame(kTruth);
  const Vector3 e = frame.enu_from_ecef(adj.ecef);
  return std::hypot(e.x(), e.y());
}

double nees(const tnav::StaticAdjustment& adj)
{
  const tnav::LocalFrame frame(kTruth);
  const Vector3 e = frame.enu_from_ecef(adj.ecef);
  return e.dot(adj.covariance.ldlt().solve(e));
}

TEST(Adjust, OneShotIsThatShot)
{
  const SensorModel m = survey_model();
  tnav::NormalGenerator g(1);
  const Station s = draw_station(offset(kTruth, 0, -300, -20), m, g);
  Shots shots;
  add(shots, shoot(s, kTruth, m, g, 0), m, 1);
  const tnav::StaticAdjustment adj = tnav::adjust_static(shots.ecef, shots.terms);
  EXPECT_LT((adj.ecef - shots.ecef[0]).norm(), 1e-6);
  EXPECT_EQ(adj.used, 1u);
  EXPECT_EQ(adj.dof, 0);
  EXPECT_TRUE(adj.consistent());
  // Its covariance is the shot's own (the 1 mm^2 floor aside), rotated to the target's frame.
  EXPECT_NEAR(adj.figures.ce90, shots.single_ce90[0], 1e-3);
}

// Shots from one tripod share its systematic errors: averaging them leaves the heading bias's
// part of the covariance as it was; only the random part shrinks.
TEST(Adjust, OneStationKeepsItsSharedErrors)
{
  const SensorModel m = survey_model();
  tnav::NormalGenerator g(2);
  const Station s = draw_station(offset(kTruth, 0, -300, -20), m, g);
  Shots shots;
  for (int k = 0; k < 10; ++k)
  {
    add(shots, shoot(s, kTruth, m, g, k), m, 1);
  }
  const tnav::StaticAdjustment adj = tnav::adjust_static(shots.ecef, shots.terms);
  const double single = *std::min_element(shots.single_ce90.begin(), shots.single_ce90.end());
  const double systematic_only = tnav::target_figures(shots.terms[0].total - shots.terms[0].own).ce90;
  EXPECT_LT(adj.figures.ce90, single);
  EXPECT_GT(adj.figures.ce90, 0.98 * systematic_only);
  EXPECT_TRUE(adj.consistent());
  EXPECT_EQ(adj.used, 10u);
}

// Two stations at bearings 90 deg apart: the two set-ups' errors are independent and average
// down. Over 200 seeds the estimate's error is within its CE90 about 90 % of the time and its
// NEES (3 degrees of freedom) averages 3.
TEST(Adjust, TwoStationsNinetyDegreesApartAgainstTruth)
{
  const SensorModel m = survey_model();
  constexpr int kSeeds = 200;
  int within = 0;
  int smaller = 0;
  int statics = 0;
  double nees_sum = 0;
  for (int seed = 0; seed < kSeeds; ++seed)
  {
    const Shots shots = two_stations(1000 + static_cast<std::uint64_t>(seed), m);
    const tnav::StaticAdjustment adj = tnav::adjust_static(shots.ecef, shots.terms);
    within += horizontal_error(adj) <= adj.figures.ce90 ? 1 : 0;
    smaller += adj.figures.ce90 < *std::min_element(shots.single_ce90.begin(), shots.single_ce90.end()) ? 1 : 0;
    statics += adj.consistent() ? 1 : 0;
    nees_sum += nees(adj);
  }
  const double mean_nees = nees_sum / kSeeds;
  std::printf("two stations, %d seeds: error within CE90 %d, CE90 below every single shot's %d, static %d, "
              "mean NEES %.3f\n",
    kSeeds, within, smaller, statics, mean_nees);
  // The mean of 200 chi-square(3) draws: 3 with a standard deviation of sqrt(6 / 200) = 0.17.
  EXPECT_GT(mean_nees, 3 - 3 * 0.17);
  EXPECT_LT(mean_nees, 3 + 3 * 0.17);
  // Coverage of the CE90: 90 % with a binomial standard deviation of 2.1 % over 200 seeds.
  EXPECT_GE(within, 0.85 * kSeeds) << "within CE90 " << within << " of " << kSeeds;
  EXPECT_EQ(smaller, kSeeds);
  // The global test at 99 %: about 2 of 200 static targets called moving.
  EXPECT_GE(statics, 0.97 * kSeeds);
}

TEST(Adjust, TwoStationsAveragesTheBiasesDown)
{
  const SensorModel m = survey_model();
  const Shots shots = two_stations(7, m);
  const tnav::StaticAdjustment adj = tnav::adjust_static(shots.ecef, shots.terms);
  // Either station alone.
  std::vector<Vector3> a_ecef, b_ecef;
  std::vector<tnav::ShotTerms> a_terms, b_terms;
  for (std::size_t i = 0; i < shots.ecef.size(); ++i)
  {
    (shots.terms[i].setup == 1 ? a_ecef : b_ecef).push_back(shots.ecef[i]);
    (shots.terms[i].setup == 1 ? a_terms : b_terms).push_back(shots.terms[i]);
  }
  const tnav::StaticAdjustment a = tnav::adjust_static(a_ecef, a_terms);
  const tnav::StaticAdjustment b = tnav::adjust_static(b_ecef, b_terms);
  EXPECT_LT(adj.figures.ce90, 0.8 * std::min(a.figures.ce90, b.figures.ce90));
  EXPECT_EQ(adj.used, 10u);
}

// A shot 5 deg off in heading is flagged and left out; the others give the target.
TEST(Adjust, BlunderIsFlaggedAndLeftOut)
{
  const SensorModel m = survey_model();
  for (std::uint64_t seed = 0; seed < 20; ++seed)
  {
    tnav::NormalGenerator g(500 + seed);
    const Station a = draw_station(offset(kTruth, 0, -300, -20), m, g);
    const Station b = draw_station(offset(kTruth, -300, 0, -10), m, g);
    Shots shots;
    for (int k = 0; k < 5; ++k)
    {
      add(shots, shoot(a, kTruth, m, g, k), m, 1);
      Observation o = shoot(b, kTruth, m, g, 100 + k);
      if (k == 2)
      {
        o.attitude.heading += 5.0;
      }
      add(shots, o, m, 2);
    }
    const tnav::StaticAdjustment adj = tnav::adjust_static(shots.ecef, shots.terms);
    ASSERT_EQ(adj.shots.size(), 10u);
    EXPECT_TRUE(adj.shots[5].blunder) << "seed " << seed;
    EXPECT_EQ(adj.used, 9u) << "seed " << seed;
    EXPECT_TRUE(adj.consistent()) << "seed " << seed;
    EXPECT_LT(horizontal_error(adj), 2.0 * adj.figures.ce90) << "seed " << seed;
    // The left-out shot's residual is its 26 m of error.
    EXPECT_GT(adj.shots[5].residual_enu.norm(), 20.0);
    // Without snooping it is kept, and the global test fails.
    const tnav::StaticAdjustment kept = tnav::adjust_static(shots.ecef, shots.terms, {}, false);
    EXPECT_EQ(kept.used, 10u);
    EXPECT_FALSE(kept.consistent());
  }
}

// A target that moves 2 m/s during ten shots does not agree with one point.
TEST(Adjust, MovingTargetFailsTheGlobalTest)
{
  const SensorModel m = survey_model();
  tnav::NormalGenerator g(9);
  const Station s = draw_station(offset(kTruth, 0, -300, -20), m, g);
  Shots shots;
  for (int k = 0; k < 10; ++k)
  {
    add(shots, shoot(s, offset(kTruth, 2.0 * k, 0, 0), m, g, k), m, 1);
  }
  const tnav::StaticAdjustment adj = tnav::adjust_static(shots.ecef, shots.terms);
  EXPECT_FALSE(adj.consistent());
  EXPECT_GT(adj.chi_square, adj.chi_square_limit);
  EXPECT_EQ(adj.dof, 3 * (static_cast<int>(adj.used) - 1));
}

// The chi-square statistic of shots from one station is the textbook one when the set-up shares
// nothing: sum of squared standardised deviations from the weighted mean.
TEST(Adjust, IndependentShotsGiveTheTextbookStatistic)
{
  SensorModel m;
  m.east.sigma = 0.5;
  m.north.sigma = 0.5;
  m.up.sigma = 0.5;
  tnav::NormalGenerator g(3);
  Station s;
  s.position = offset(kTruth, 0, -300, -20);
  Shots shots;
  for (int k = 0; k < 6; ++k)
  {
    add(shots, shoot(s, kTruth, m, g, k), m, 1);
  }
  const tnav::StaticAdjustment adj = tnav::adjust_static(shots.ecef, shots.terms, {}, false);
  Vector3 mean = Vector3::Zero();
  for (const Vector3& e : shots.ecef)
  {
    mean += e / 6.0;
  }
  double chi = 0;
  for (const Vector3& e : shots.ecef)
  {
    chi += (e - mean).squaredNorm() / (0.25 + 1e-6);
  }
  EXPECT_LT((adj.ecef - mean).norm(), 1e-9);
  EXPECT_NEAR(adj.chi_square, chi, 1e-6 * chi);
  EXPECT_NEAR(adj.chi_square_limit, tnav::chi_square_quantile(0.99, 15), 1e-9);
  EXPECT_NEAR(adj.covariance(0, 0), (0.25 + 1e-6) / 6.0, 1e-9);
}

} // namespace

namespace
{

tnav::TargetShot target_shot(const Observation& o, const SensorModel& m, std::int64_t setup)
{
  tnav::SessionModels session;
  session.imported = m;
  return {tnav::derive_shot(o, tnav::ShotSigma{}, session, false, 0), setup, 0, std::nullopt};
}

// One shot: the named target is that shot, to the last digit.
// Two static targets 134 m apart, each shot five times from each of the same two stations: their
// estimates share both set-ups' systematic errors, so the difference between them is far better
// known than either. The covariance of (B - A) from the estimates' errors (shot.hpp
// `difference_covariance`) against the scatter of the difference over 1500 simulated surveys, and
// against the sum of their covariances that independent estimates would have.
TEST(Adjust, PairOfAdjustedTargetsAgainstMonteCarlo)
{
  const SensorModel m = survey_model();
  const Geodetic target_b = offset(kTruth, 120, 60, 5);
  const tnav::LocalFrame frame(kTruth);
  const Vector3 truth = frame.rotate_to_enu(tnav::to_ecef(target_b) - tnav::to_ecef(kTruth));
  constexpr int kRuns = 1500;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  tnav::Covariance3 predicted = tnav::Covariance3::Zero();
  tnav::Covariance3 independent = tnav::Covariance3::Zero();
  for (int run = 0; run < kRuns; ++run)
  {
    tnav::NormalGenerator g(9000 + static_cast<std::uint64_t>(run));
    const Station a = draw_station(offset(kTruth, 0, -300, -20), m, g);
    const Station b = draw_station(offset(kTruth, -300, 0, -10), m, g);
    Shots shots_a;
    Shots shots_b;
    for (int k = 0; k < 5; ++k)
    {
      add(shots_a, shoot(a, kTruth, m, g, k), m, 1);
      add(shots_a, shoot(b, kTruth, m, g, 100 + k), m, 2);
      add(shots_b, shoot(a, target_b, m, g, 10 + k), m, 1);
      add(shots_b, shoot(b, target_b, m, g, 110 + k), m, 2);
    }
    const tnav::StaticAdjustment adj_a = tnav::adjust_static(shots_a.ecef, shots_a.terms, {}, false);
    const tnav::StaticAdjustment adj_b = tnav::adjust_static(shots_b.ecef, shots_b.terms, {}, false);
    const Vector3 error = frame.rotate_to_enu(adj_b.ecef - adj_a.ecef) - truth;
    scatter += error * error.transpose() / kRuns;
    predicted += tnav::difference_covariance(adj_a.errors, adj_b.errors, frame) / kRuns;
    independent += (frame.rotation().transpose() * (adj_a.errors.covariance_ecef + adj_b.errors.covariance_ecef) *
                     frame.rotation()) /
                   kRuns;
  }
  // The variance of a sample variance of 1500 normal draws is within 2 sqrt(2 / 1500) = 7 % at 2 sigma.
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(scatter(k, k) / predicted(k, k), 1.0, 0.1) << "axis " << k << "\nscatter\n" << scatter
                                                           << "\npredicted\n" << predicted;
  }
  const double horizontal = predicted(0, 0) + predicted(1, 1);
  EXPECT_LT(horizontal, 0.5 * (independent(0, 0) + independent(1, 1)))
    << "predicted\n" << predicted << "\nindependent\n" << independent;
}

TEST(NamedTarget, OneShotGivesTheShotsOwnNumbers)
{
  const SensorModel m = survey_model();
  tnav::NormalGenerator g(4);
  const Station s = draw_station(offset(kTruth, 0, -300, -20), m, g);
  const tnav::TargetShot shot = target_shot(shoot(s, kTruth, m, g, 0), m, 1);
  const tnav::TargetEstimate e = tnav::estimate_target(std::span(&shot, 1), tnav::LocalFrame(s.position));
  EXPECT_EQ(e.motion, tnav::Motion::static_target);
  EXPECT_FALSE(e.motion_given);
  EXPECT_EQ(e.fix.ecef, tnav::shot_fix(shot.shot).ecef);
  EXPECT_EQ(e.figures.ce90, tnav::shot_figures(shot.shot).ce90);
  EXPECT_EQ(e.shots, 1u);
}

// Shots of a target driving at 10 m/s are decided moving and tracked; given static, the same
// shots are adjusted as one point.
TEST(NamedTarget, MotionDecidedOrGiven)
{
  const SensorModel m = survey_model();
  tnav::NormalGenerator g(5);
  const Station s = draw_station(offset(kTruth, 0, -300, -20), m, g);
  std::vector<tnav::TargetShot> shots;
  for (int k = 0; k < 10; ++k)
  {
    shots.push_back(target_shot(shoot(s, offset(kTruth, 10.0 * k, 0, 0), m, g, 100.0 + k), m, 1));
  }
  const tnav::LocalFrame frame(s.position);
  const tnav::TargetEstimate moving = tnav::estimate_target(shots, frame);
  EXPECT_EQ(moving.motion, tnav::Motion::moving);
  ASSERT_TRUE(moving.track.has_value());
  EXPECT_EQ(moving.first_time, 100.0);
  EXPECT_EQ(moving.last_time, 109.0);
  // The latest fix is near the last truth (90 m east of the start).
  const Vector3 last = tnav::LocalFrame(offset(kTruth, 90, 0, 0)).enu_from_ecef(moving.fix.ecef);
  EXPECT_LT(last.head<2>().norm(), 2 * moving.figures.ce90);
  EXPECT_GT(moving.chi_square, moving.chi_square_limit);

  shots.back().given = tnav::Motion::static_target;
  const tnav::TargetEstimate given = tnav::estimate_target(shots, frame);
  EXPECT_EQ(given.motion, tnav::Motion::static_target);
  EXPECT_TRUE(given.motion_given);
  EXPECT_FALSE(given.track.has_value());
}

} // namespace
