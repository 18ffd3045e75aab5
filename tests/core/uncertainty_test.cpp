// Uncertainty: the accuracy figures against closed forms and Monte Carlo, and first-order
// propagation against Monte Carlo through the exact (non-linear) positioning.

#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/uncertainty.hpp>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace
{

using tnav::Observation;
using tnav::Vector3;

double radius(std::initializer_list<double> variances, double p)
{
  const std::vector<double> v(variances);
  return tnav::radius_holding(v, p);
}

TEST(RadiusHolding, ClosedForms)
{
  // 1D: normal quantiles. 2D circular: Rayleigh, sqrt(-2 ln(1 - p)). 3D spherical: chi(3)
  // quantiles (chi-square 3 dof: 2.365974 at 50 %, 6.251389 at 90 %).
  EXPECT_NEAR(radius({1}, 0.5), 0.6744897502, 1e-9);
  EXPECT_NEAR(radius({4}, 0.9), 2 * 1.6448536270, 1e-9);
  EXPECT_NEAR(radius({1, 1}, 0.5), std::sqrt(2 * std::log(2.0)), 1e-7);
  EXPECT_NEAR(radius({9, 9}, 0.9), 3 * std::sqrt(-2 * std::log(0.1)), 1e-6);
  EXPECT_NEAR(radius({1, 1, 1}, 0.5), std::sqrt(2.365974), 1e-6);
  EXPECT_NEAR(radius({1, 1, 1}, 0.9), std::sqrt(6.251389), 1e-6);
}

TEST(RadiusHolding, DegenerateCovariances)
{
  // A zero variance reduces the dimension: the figures become those of the lower dimension.
  EXPECT_NEAR(radius({1, 0}, 0.9), 1.6448536270, 1e-4);
  EXPECT_NEAR(radius({0, 1}, 0.5), 0.6744897502, 1e-4);
  EXPECT_NEAR(radius({1, 1, 0}, 0.9), std::sqrt(-2 * std::log(0.1)), 1e-4);
  EXPECT_NEAR(radius({0, 0, 1}, 0.9), 1.6448536270, 1e-3);
  EXPECT_EQ(radius({0, 0}, 0.9), 0);
  EXPECT_EQ(radius({0, 0, 0}, 0.5), 0);
}

TEST(RadiusHolding, EllipticalAgainstMonteCarlo)
{
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z;
  constexpr int kDraws = 1'000'000;
  for (const std::array<double, 3> l : {std::array{4.0, 1.0, 0.25}, std::array{1.0, 0.01, 0.5}, std::array{25.0, 25.0, 1.0}})
  {
    std::vector<double> r2(kDraws);
    std::vector<double> r3(kDraws);
    for (int i = 0; i < kDraws; ++i)
    {
      const double x = std::sqrt(l[0]) * z(rng);
      const double y = std::sqrt(l[1]) * z(rng);
      const double w = std::sqrt(l[2]) * z(rng);
      r2[static_cast<std::size_t>(i)] = std::hypot(x, y);
      r3[static_cast<std::size_t>(i)] = std::sqrt(x * x + y * y + w * w);
    }
    for (const double p : {0.5, 0.9})
    {
      const auto quantile = [p](std::vector<double> v) {
        const auto k = static_cast<std::ptrdiff_t>(p * static_cast<double>(v.size()));
        std::nth_element(v.begin(), v.begin() + k, v.end());
        return v[static_cast<std::size_t>(k)];
      };
      const std::array<double, 2> l2{l[0], l[1]};
      EXPECT_NEAR(tnav::radius_holding(l2, p) / quantile(r2), 1.0, 3e-3) << l[0] << ' ' << l[1] << ' ' << p;
      EXPECT_NEAR(tnav::radius_holding(l, p) / quantile(r3), 1.0, 3e-3) << l[0] << ' ' << l[1] << ' ' << l[2];
    }
  }
}

TEST(Accuracy, EllipsoidOfADiagonalCovariance)
{
  const tnav::Covariance3 c = Vector3(4, 1, 9).asDiagonal();
  const tnav::Accuracy a = tnav::accuracy(c);
  EXPECT_NEAR(a.ellipsoid.semi_axes[0], 3, 1e-12);
  EXPECT_NEAR(a.ellipsoid.semi_axes[1], 2, 1e-12);
  EXPECT_NEAR(a.ellipsoid.semi_axes[2], 1, 1e-12);
  EXPECT_NEAR(std::abs(a.ellipsoid.axes_enu(2, 0)), 1, 1e-12); // the largest axis is up
  EXPECT_NEAR(std::abs(a.ellipsoid.axes_enu(0, 1)), 1, 1e-12); // then east
  EXPECT_NEAR(a.ellipsoid.axes_enu.determinant(), 1, 1e-12);
  EXPECT_NEAR(a.le90, 3 * 1.6448536270, 1e-9);
  EXPECT_NEAR(a.ce90, radius({4, 1}, 0.9), 1e-12);
  EXPECT_GT(a.ce90, a.cep50);
  EXPECT_GT(a.sep90, a.sep50);
}

TEST(SensorModel, PaperFigures)
{
  const tnav::SensorModel m = tnav::SensorModel::paper();
  EXPECT_EQ(m.east.bias, 0.2);
  EXPECT_EQ(m.north.bias, 0.2);
  EXPECT_EQ(m.heading.bias, 0.2);
  EXPECT_EQ(m.pitch.bias, 0.1);
  EXPECT_EQ(m.range.proportional.bias, 0.0015);
  EXPECT_NEAR(m.range.sigma_at(1000), 1.5, 1e-12);
}

TEST(Propagation, SingleSourcesMatchTheErrorFormulas)
{
  // NOTES.md section 4: position |(dE, dN, dU)|, range |dd|, attitude d sqrt((dH cos p)^2 + dp^2).
  const Observation obs{0, {45, 126, 200}, {30, 2, 0}, 1000};
  tnav::SensorModel position;
  position.east.bias = 0.2;
  position.north.bias = 0.2;
  EXPECT_NEAR(std::sqrt(tnav::target_covariance(obs, position).trace()), 0.2828427, 1e-6);
  tnav::SensorModel range;
  range.range.proportional.bias = 0.0015;
  EXPECT_NEAR(std::sqrt(tnav::target_covariance(obs, range).trace()), 1.5, 1e-9);
  tnav::SensorModel attitude;
  attitude.heading.bias = 0.2;
  attitude.pitch.bias = 0.1;
  const double dh = 0.2 * M_PI / 180;
  const double dp = 0.1 * M_PI / 180;
  const double expected = 1000 * std::hypot(dh * std::cos(2 * M_PI / 180), dp);
  EXPECT_NEAR(std::sqrt(tnav::target_covariance(obs, attitude).trace()), expected, 1e-9);
}

// The error of the target in the observer's ENU frame when the inputs are perturbed, through the
// exact positioning (not the linearisation under test).
Vector3 perturbed_error(const Observation& truth, const tnav::TargetFix& true_fix, const tnav::LocalFrame& frame,
  const Vector3& observer_error_enu, double heading_error, double pitch_error, double range_error)
{
  Observation measured = truth;
  measured.observer = frame.geodetic(observer_error_enu);
  measured.attitude.heading += heading_error;
  measured.attitude.pitch += pitch_error;
  measured.range += range_error;
  return frame.rotate_to_enu(tnav::locate(measured).ecef - true_fix.ecef);
}

TEST(Propagation, AgreesWithMonteCarlo)
{
  // 1e5 draws per case: the empirical covariance's diagonal within 3 % of J Sigma J^T (the
  // sampling error of a variance is sqrt(2 / 1e5) = 0.45 %), ranges 1 m .. 5 km, pitch to 60 deg.
  tnav::SensorModel model;
  model.east.sigma = 0.2;
  model.north.sigma = 0.3;
  model.up.sigma = 0.5;
  model.heading.sigma = 0.2;
  model.pitch.sigma = 0.1;
  model.range.constant.sigma = 0.05;
  model.range.proportional.sigma = 0.0015;
  std::mt19937_64 rng(2026);
  std::normal_distribution<double> z;
  constexpr int kDraws = 100'000;
  for (const double range : {1.0, 50.0, 1000.0, 5000.0})
  {
    for (const double pitch : {-30.0, 0.0, 2.0, 60.0})
    {
      const Observation truth{0, {45, 126, 200}, {30, pitch, 0}, range};
      const tnav::TargetFix fix = tnav::locate(truth);
      const tnav::LocalFrame frame(truth.observer);
      const tnav::Covariance3 analytic = tnav::target_covariance(truth, model);
      tnav::Covariance3 empirical = tnav::Covariance3::Zero();
      for (int i = 0; i < kDraws; ++i)
      {
        const Vector3 e = perturbed_error(truth, fix, frame,
          Vector3(model.east.sigma * z(rng), model.north.sigma * z(rng), model.up.sigma * z(rng)),
          model.heading.sigma * z(rng), model.pitch.sigma * z(rng), model.range.sigma_at(range) * z(rng));
        empirical += e * e.transpose();
      }
      empirical /= kDraws;
      for (int k = 0; k < 3; ++k)
      {
        EXPECT_NEAR(empirical(k, k) / analytic(k, k), 1.0, 0.03) << "range " << range << " pitch " << pitch << " axis " << k;
      }
    }
  }
}

TEST(Propagation, DifferenceFromOneSpotDoesNotCarryThePositionTwice)
{
  const Observation a{0, {45, 126, 200}, {30, 2, 0}, 800};
  const Observation b{1, {45, 126, 200}, {75, -1, 0}, 650};
  tnav::SensorModel position;
  position.east.sigma = 0.3;
  position.north.sigma = 0.3;
  position.up.sigma = 0.6;
  EXPECT_NEAR(tnav::difference_covariance(a, b, position, true).norm(), 0, 1e-15);
  // From two independent fixes the random position errors add.
  const tnav::Covariance3 two_fixes = tnav::difference_covariance(a, b, position, false);
  EXPECT_NEAR(two_fixes(0, 0), 2 * 0.09, 1e-12);
  EXPECT_NEAR(two_fixes(2, 2), 2 * 0.36, 1e-12);
  // A shared attitude bias cancels for two targets in the same direction at the same range.
  tnav::SensorModel bias;
  bias.heading.bias = 0.5;
  bias.pitch.bias = 0.2;
  Observation c = a;
  c.time = 2;
  EXPECT_NEAR(tnav::difference_covariance(a, c, bias, true).norm(), 0, 1e-12);
}

TEST(Propagation, DifferenceAgreesWithMonteCarlo)
{
  // Shared systematic errors drawn once per pair, random errors per shot.
  tnav::SensorModel model = tnav::SensorModel::paper();
  model.heading.sigma = 0.05;
  model.pitch.sigma = 0.03;
  model.range.constant.sigma = 0.02;
  model.east.sigma = 0.1;
  model.north.sigma = 0.1;
  const Observation a{0, {45, 126, 200}, {30, 2, 0}, 900};
  const Observation b{1, {45, 126, 200}, {110, -3, 0}, 400};
  const tnav::TargetFix fa = tnav::locate(a);
  const tnav::TargetFix fb = tnav::locate(b);
  const tnav::LocalFrame frame(a.observer);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> z;
  constexpr int kDraws = 100'000;
  tnav::Covariance3 empirical = tnav::Covariance3::Zero();
  for (int i = 0; i < kDraws; ++i)
  {
    const Vector3 position(model.east.bias * z(rng) + model.east.sigma * z(rng),
      model.north.bias * z(rng) + model.north.sigma * z(rng), 0);
    const double heading = model.heading.bias * z(rng);
    const double pitch = model.pitch.bias * z(rng);
    const double scale = model.range.proportional.bias * z(rng);
    const auto shot = [&](const Observation& o, const tnav::TargetFix& f) {
      return perturbed_error(o, f, frame, position, heading + model.heading.sigma * z(rng),
        pitch + model.pitch.sigma * z(rng), scale * o.range + model.range.constant.sigma * z(rng));
    };
    const Vector3 d = shot(b, fb) - shot(a, fa);
    empirical += d * d.transpose();
  }
  empirical /= kDraws;
  const tnav::Covariance3 analytic = tnav::difference_covariance(a, b, model, true);
  for (int k = 0; k < 3; ++k)
  {
    EXPECT_NEAR(empirical(k, k) / analytic(k, k), 1.0, 0.03) << "axis " << k;
  }
}

} // namespace

namespace
{

TEST(InverseUncertainty, AgainstMonteCarlo)
{
  const Vector3 delta(300, 400, -50);
  tnav::Covariance3 c;
  c << 0.04, 0.01, 0.0, 0.01, 0.09, 0.02, 0.0, 0.02, 0.25;
  const tnav::InverseUncertainty u = tnav::inverse_uncertainty(delta, c);
  const Eigen::LLT<tnav::Covariance3> llt(c);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> z;
  constexpr int kDraws = 100'000;
  std::array<double, 5> sum_sq{};
  const auto measures = [](const Vector3& d) {
    return std::array<double, 5>{d.norm(), std::hypot(d.x(), d.y()), d.z(), std::atan2(d.x(), d.y()) * 180 / M_PI,
      std::atan2(d.z(), std::hypot(d.x(), d.y())) * 180 / M_PI};
  };
  const auto truth = measures(delta);
  for (int i = 0; i < kDraws; ++i)
  {
    const Vector3 d = delta + llt.matrixL() * Vector3(z(rng), z(rng), z(rng));
    const auto m = measures(d);
    for (std::size_t k = 0; k < 5; ++k)
    {
      sum_sq[k] += (m[k] - truth[k]) * (m[k] - truth[k]);
    }
  }
  const std::array<double, 5> analytic{u.slant_range, u.horizontal_range, u.height_difference, u.azimuth, u.elevation};
  for (std::size_t k = 0; k < 5; ++k)
  {
    EXPECT_NEAR(std::sqrt(sum_sq[k] / kDraws) / analytic[k], 1.0, 0.015) << "measure " << k;
  }
  EXPECT_TRUE(std::isnan(tnav::inverse_uncertainty(Vector3(0, 0, 10), c).azimuth));
}

} // namespace
