// Uncertainty: the accuracy figures against closed forms and Monte Carlo, and first-order
// propagation against Monte Carlo through the exact (non-linear) positioning.

#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/uncertainty.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <random>
#include <vector>

namespace
{

using tnav::Observation;
using tnav::Vector3;

// The quadrature tnav used before (Gauss-Legendre by trapezoid over the sphere's octant, 24 x 33
// chi(3) CDFs per evaluation; about 0.2 ms a figure), kept verbatim as the reference the fast
// method is compared with.
namespace legacy
{
// Gauss-Legendre nodes and weights on [0, 1], computed once by Newton's method on P_n.
template <int N>
struct GaussLegendre01
{
  std::array<double, N> x{};
  std::array<double, N> w{};
  GaussLegendre01()
  {
    for (int i = 0; i < N; ++i)
    {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (N + 0.5));
      double dp = 0;
      for (int iter = 0; iter < 100; ++iter)
      {
        double p0 = 1;
        double p1 = z;
        for (int k = 2; k <= N; ++k)
        {
          const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = N * (z * p1 - p0) / (z * z - 1);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16)
        {
          break;
        }
      }
      x[static_cast<std::size_t>(i)] = 0.5 * (1 - z);
      w[static_cast<std::size_t>(i)] = 1 / ((1 - z * z) * dp * dp); // 2 / ((1 - z^2) P'^2), halved for [0, 1]
    }
  }
};

// Probability that |x| < R for x ~ N(0, diag(variances)), and its derivative in R.
// Dimension 2: x = r_z (s1 cos t, s2 sin t) with r_z Rayleigh and t uniform, so
//   P(R) = (2 / pi) int_0^{pi/2} F2(R / s(t)) dt,  s(t)^2 = l1 cos^2 t + l2 sin^2 t,
// with F2 the CDF of a chi with 2 degrees of freedom; the integrand is smooth and periodic, so
// the trapezoid rule converges exponentially. Dimension 3 likewise over the unit sphere's octant,
// Gauss-Legendre in u = cos(polar angle) and trapezoid in azimuth, with F3 the chi(3) CDF. This
// form stays well-behaved for degenerate (zero) variances, where the density form does not.
struct Cdf
{
  double p = 0;
  double dp = 0;
};

Cdf cdf2(double l1, double l2, double r)
{
  constexpr int kNodes = 64;
  Cdf out;
  for (int k = 0; k <= kNodes; ++k)
  {
    const double t = 0.5 * std::numbers::pi * k / kNodes;
    const double weight = (k == 0 || k == kNodes) ? 0.5 : 1.0;
    const double c = std::cos(t);
    const double s = std::sqrt(l1 * c * c + l2 * (1 - c * c));
    if (s == 0)
    {
      out.p += weight;
      continue;
    }
    const double x = r / s;
    const double e = std::exp(-0.5 * x * x);
    out.p += weight * (1 - e);
    out.dp += weight * x * e / s;
  }
  out.p /= kNodes;
  out.dp /= kNodes;
  return out;
}

Cdf cdf3(double l1, double l2, double l3, double r)
{
  constexpr int kAzimuths = 32;
  static const GaussLegendre01<24> gl;
  const double sqrt_2_over_pi = std::sqrt(2 / std::numbers::pi);
  Cdf out;
  for (std::size_t i = 0; i < gl.x.size(); ++i)
  {
    const double u = gl.x[i];
    Cdf ring;
    for (int k = 0; k <= kAzimuths; ++k)
    {
      const double t = 0.5 * std::numbers::pi * k / kAzimuths;
      const double weight = (k == 0 || k == kAzimuths) ? 0.5 : 1.0;
      const double c = std::cos(t);
      const double s = std::sqrt(l3 * u * u + (1 - u * u) * (l1 * c * c + l2 * (1 - c * c)));
      if (s == 0)
      {
        ring.p += weight;
        continue;
      }
      const double x = r / s;
      const double e = std::exp(-0.5 * x * x);
      ring.p += weight * (std::erf(x / std::numbers::sqrt2) - sqrt_2_over_pi * x * e);
      ring.dp += weight * sqrt_2_over_pi * x * x * e / s;
    }
    out.p += gl.w[i] * ring.p / kAzimuths;
    out.dp += gl.w[i] * ring.dp / kAzimuths;
  }
  return out;
}

// Standard normal quantile, by bisection on erfc (used once per figure, not on a hot path).
double normal_quantile(double p)
{
  double lo = -40;
  double hi = 40;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i)
  {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::numbers::sqrt2) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double radius_holding(std::span<const double> variances, double probability)
{
  if (!(probability > 0 && probability < 1))
  {
    throw std::invalid_argument("radius_holding: probability must be in (0, 1)");
  }
  std::array<double, 3> l{0, 0, 0};
  if (variances.empty() || variances.size() > 3)
  {
    throw std::invalid_argument("radius_holding: 1 to 3 variances");
  }
  double sum = 0;
  double sum_sq = 0;
  for (std::size_t i = 0; i < variances.size(); ++i)
  {
    l[i] = std::max(0.0, variances[i]);
    sum += l[i];
    sum_sq += l[i] * l[i];
  }
  if (!(sum > 0))
  {
    return std::isnan(sum) ? std::nan("") : 0.0;
  }
  if (variances.size() == 1)
  {
    return std::sqrt(l[0]) * normal_quantile(0.5 * (1 + probability));
  }
  const auto cdf = [&](double r) { return variances.size() == 2 ? cdf2(l[0], l[1], r) : cdf3(l[0], l[1], l[2], r); };
  // Start from a scaled chi-square with the same first two moments (Wilson-Hilferty quantile);
  // Newton's method, kept inside a bracket, then needs a few steps.
  const double h = sum * sum / sum_sq;
  const double g = sum_sq / sum;
  const double z = normal_quantile(probability);
  const double wh = h * std::pow(std::max(0.0, 1 - 2 / (9 * h) + z * std::sqrt(2 / (9 * h))), 3);
  double r = std::sqrt(std::max(g * wh, 1e-6 * sum));
  double lo = 0;
  double hi = 10 * std::sqrt(sum);
  for (int i = 0; i < 60; ++i)
  {
    const Cdf c = cdf(r);
    const double f = c.p - probability;
    (f < 0 ? lo : hi) = r;
    double next = c.dp > 0 ? r - f / c.dp : 0.5 * (lo + hi);
    if (!(next > lo && next < hi))
    {
      next = 0.5 * (lo + hi);
    }
    if (std::abs(next - r) <= 1e-10 * r)
    {
      return next;
    }
    r = next;
  }
  return r;
}

} // namespace legacy

double radius(std::initializer_list<double> variances, double p)
{
  const std::vector<double> v(variances);
  return tnav::radius_holding(v, p);
}

// chi(3) CDF in closed form, and its quantile by bisection.
double chi3_quantile(double p)
{
  double lo = 0;
  double hi = 20;
  for (int i = 0; i < 200; ++i)
  {
    const double x = 0.5 * (lo + hi);
    const double f = std::erf(x / std::sqrt(2.0)) - std::sqrt(2 / M_PI) * x * std::exp(-0.5 * x * x);
    (f < p ? lo : hi) = x;
  }
  return 0.5 * (lo + hi);
}

// Radius holding p when one variance is l1 and the other two are equal (l2): conditioning on the
// single axis, P(R) = erf(m / sqrt 2) - 2 int_0^m phi(z) exp(-(R^2 - l1 z^2) / (2 l2)) dz with
// m = R / sqrt(l1) (an independent route: it conditions on another axis than the method under
// test). For l2 < l1 the integrand has a boundary layer of width l2 / R at z = m, so z = m - e^v
// and Simpson's rule on 20000 intervals of v in [ln(1e-16 m), ln m]; else Simpson in z. Then bisection.
double two_equal_axes_radius(double l1, double l2, double p)
{
  const auto cdf = [&](double r) {
    const double m = r / std::sqrt(l1);
    constexpr int kN = 20000;
    double sum = 0;
    if (l2 >= l1)
    {
      // No boundary layer (the exponent varies slowly): plain Simpson over |z| < min(m, 40).
      const double e = std::min(m, 40.0);
      const double step = e / kN;
      for (int i = 0; i <= kN; ++i)
      {
        const double z = step * i;
        const double f = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI) * std::exp(-(r * r - l1 * z * z) / (2 * l2));
        sum += f * ((i == 0 || i == kN) ? 1 : (i % 2 == 1 ? 4 : 2));
      }
      return std::erf(e / std::sqrt(2.0)) - 2 * sum * step / 3;
    }
    const double v0 = std::log(1e-16 * m);
    const double step = (std::log(m) - v0) / kN;
    for (int i = 0; i <= kN; ++i)
    {
      const double t = std::exp(v0 + step * i); // m - z
      const double z = m - t;
      const double f = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI) *
                       std::exp(-std::max(0.0, t * (2 * m - t)) * l1 / (2 * l2)) * t;
      sum += f * ((i == 0 || i == kN) ? 1 : (i % 2 == 1 ? 4 : 2));
    }
    return std::erf(m / std::sqrt(2.0)) - 2 * sum * step / 3;
  };
  double lo = 0;
  double hi = 10 * std::sqrt(l1 + 2 * l2);
  for (int i = 0; i < 100; ++i)
  {
    const double r = 0.5 * (lo + hi);
    (cdf(r) < p ? lo : hi) = r;
  }
  return 0.5 * (lo + hi);
}

TEST(RadiusHolding, ClosedFormsToTheLastDigits)
{
  const double z75 = 0.6744897501960817;  // normal quantile of 0.75
  const double z95 = 1.6448536269514722;  // of 0.95
  EXPECT_NEAR(radius({1}, 0.5), z75, 1e-14);
  EXPECT_NEAR(radius({4}, 0.9), 2 * z95, 1e-14);
  EXPECT_NEAR(radius({2.5, 2.5}, 0.5) / std::sqrt(2.5 * 2 * std::log(2.0)), 1, 1e-12);
  EXPECT_NEAR(radius({9, 9}, 0.9) / (3 * std::sqrt(-2 * std::log(0.1))), 1, 1e-12);
  for (const double p : {0.5, 0.9, 0.99})
  {
    EXPECT_NEAR(radius({1, 1, 1}, p) / chi3_quantile(p), 1, 1e-12) << p;
    EXPECT_NEAR(radius({7, 7, 7}, p) / (std::sqrt(7.0) * chi3_quantile(p)), 1, 1e-12) << p;
  }
  // Degenerate (zero) axes: exactly the lower dimension's figure.
  EXPECT_NEAR(radius({1, 0}, 0.9), z95, 1e-14);
  EXPECT_NEAR(radius({0, 1}, 0.5), z75, 1e-14);
  EXPECT_NEAR(radius({1, 1, 0}, 0.9) / std::sqrt(-2 * std::log(0.1)), 1, 1e-12);
  EXPECT_NEAR(radius({0, 0, 1}, 0.9), z95, 1e-14);
  EXPECT_NEAR(radius({0, 4, 0}, 0.5), 2 * z75, 1e-14);
  EXPECT_TRUE(std::isnan(radius({1, std::nan(""), 1}, 0.5)));
}

TEST(RadiusHolding, ThreeAxesAgainstAnIndependentIntegral)
{
  // One axis and two equal ones, ratios 1 : 1e-6 up to equal and the other way round.
  for (const double ratio : {1.0, 0.7, 0.3, 0.1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6})
  {
    for (const double p : {0.5, 0.9})
    {
      const double big_one = two_equal_axes_radius(1, ratio, p);
      EXPECT_NEAR(radius({1, ratio, ratio}, p) / big_one, 1, 1e-9) << ratio << ' ' << p;
      const double big_two = two_equal_axes_radius(ratio, 1, p);
      EXPECT_NEAR(radius({1, 1, ratio}, p) / big_two, 1, 1e-9) << ratio << ' ' << p;
    }
  }
}

TEST(RadiusHolding, AgreesWithTheQuadratureItReplaced)
{
  // Every ratio from 1 : 1e-6 to equal, zero axes included. 2D agrees to 1e-9. In 3D the old
  // quadrature itself is off by up to 1.1e-6 where one or two axes are below 1e-2 of the largest
  // (ThreeAxesAgainstAnIndependentIntegral shows the new figures to 1e-9 there), so the bound is
  // 1.5e-6, and 1e-6 where the old one converged.
  const std::vector<double> ratios{1.0, 0.5, 0.1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 0.0};
  double worst = 0;
  for (const double a : ratios)
  {
    for (const double b : ratios)
    {
      if (b > a)
      {
        continue;
      }
      for (const double p : {0.5, 0.9})
      {
        for (const double scale : {1e-4, 1.0, 1e4})
        {
          const std::array<double, 3> l3{scale * b, scale, scale * a}; // any order
          const std::array<double, 2> l2{scale * a, scale};
          const double new3 = tnav::radius_holding(l3, p);
          const double old3 = legacy::radius_holding(l3, p);
          const double new2 = tnav::radius_holding(l2, p);
          const double old2 = legacy::radius_holding(l2, p);
          if (a > 0)
          {
            EXPECT_NEAR(new2 / old2, 1, 1e-9) << a << ' ' << p;
          }
          EXPECT_NEAR(new3 / old3, 1, a >= 0.1 && b >= 0.1 ? 1e-6 : 1.5e-6) << a << ' ' << b << ' ' << p;
          worst = std::max(worst, std::abs(new3 / old3 - 1));
        }
      }
    }
  }
  RecordProperty("worst_relative_difference_3d", std::to_string(worst));
}

TEST(Accuracy, FiguresAreThoseOfRadiusHolding)
{
  tnav::Covariance3 c;
  c << 4, 1, 0.5, 1, 2, 0.2, 0.5, 0.2, 1;
  const tnav::Accuracy a = tnav::accuracy(c);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> all(c);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> h(c.topLeftCorner<2, 2>());
  const std::array<double, 3> l3{all.eigenvalues()[0], all.eigenvalues()[1], all.eigenvalues()[2]};
  const std::array<double, 2> l2{h.eigenvalues()[0], h.eigenvalues()[1]};
  EXPECT_NEAR(a.sep50 / legacy::radius_holding(l3, 0.5), 1, 1e-6);
  EXPECT_NEAR(a.sep90 / legacy::radius_holding(l3, 0.9), 1, 1e-6);
  EXPECT_NEAR(a.cep50 / legacy::radius_holding(l2, 0.5), 1, 1e-9);
  EXPECT_NEAR(a.ce90 / legacy::radius_holding(l2, 0.9), 1, 1e-9);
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
  // docs/method.md section 4: position |(dE, dN, dU)|, range |dd|, attitude d sqrt((dH cos p)^2 + dp^2).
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

// The covariance of a difference of two shots of one set-up (shot.hpp).
tnav::Covariance3 difference(const Observation& a, const Observation& b, const tnav::SensorModel& model)
{
  return tnav::difference_covariance(tnav::shot_errors(tnav::shot_terms({a, model}, 1)),
    tnav::shot_errors(tnav::shot_terms({b, model}, 1)), tnav::LocalFrame(a.observer));
}

TEST(Propagation, DifferenceFromOneSpotDoesNotCarryThePositionTwice)
{
  const Observation a{0, {45, 126, 200}, {30, 2, 0}, 800};
  const Observation b{1, {45, 126, 200}, {75, -1, 0}, 650};
  tnav::SensorModel position;
  position.east.sigma = 0.3;
  position.north.sigma = 0.3;
  position.up.sigma = 0.6;
  EXPECT_NEAR(difference(a, b, position).norm(), 0, 1e-15);
  // From two independent fixes (1 m apart) the random position errors add.
  Observation b_elsewhere = b;
  b_elsewhere.observer = tnav::LocalFrame(b.observer).geodetic(Vector3(1, 0, 0));
  const tnav::Covariance3 two_fixes = difference(a, b_elsewhere, position);
  EXPECT_NEAR(two_fixes(0, 0), 2 * 0.09, 1e-12);
  EXPECT_NEAR(two_fixes(2, 2), 2 * 0.36, 1e-12);
  // A shared attitude bias cancels for two targets in the same direction at the same range.
  tnav::SensorModel bias;
  bias.heading.bias = 0.5;
  bias.pitch.bias = 0.2;
  Observation c = a;
  c.time = 2;
  EXPECT_NEAR(difference(a, c, bias).norm(), 0, 1e-12);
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
  const tnav::Covariance3 analytic = difference(a, b, model);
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
