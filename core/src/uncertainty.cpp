#include <tnav/core/uncertainty.hpp>

#include <GeographicLib/Math.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace tnav
{
namespace
{

constexpr double kDegree = std::numbers::pi / 180;

ErrorVector variances(const SensorModel& m, bool systematic)
{
  const auto v = [systematic](const ErrorSource& e) { return systematic ? e.bias * e.bias : e.sigma * e.sigma; };
  ErrorVector out;
  out << v(m.east), v(m.north), v(m.up), v(m.heading) * kDegree * kDegree, v(m.pitch) * kDegree * kDegree,
    v(m.range.constant), v(m.range.proportional);
  return out;
}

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

} // namespace

SensorModel SensorModel::paper()
{
  SensorModel m;
  m.east.bias = 0.2;
  m.north.bias = 0.2;
  m.heading.bias = 0.2;
  m.pitch.bias = 0.1;
  m.range.proportional.bias = 0.0015;
  return m;
}

ErrorVector systematic_variances(const SensorModel& model)
{
  return variances(model, true);
}

ErrorVector random_variances(const SensorModel& model)
{
  return variances(model, false);
}

TargetJacobian target_jacobian(const Observation& observation)
{
  double sin_h = 0;
  double cos_h = 0;
  double sin_p = 0;
  double cos_p = 0;
  GeographicLib::Math::sincosd(observation.attitude.heading, sin_h, cos_h);
  GeographicLib::Math::sincosd(observation.attitude.pitch, sin_p, cos_p);
  const double d = observation.range;
  const Vector3 unit(cos_p * sin_h, cos_p * cos_h, sin_p);
  TargetJacobian j;
  j.leftCols<3>().setIdentity();
  j.col(3) = d * Vector3(cos_p * cos_h, -cos_p * sin_h, 0);
  j.col(4) = d * Vector3(-sin_p * sin_h, -sin_p * cos_h, cos_p);
  j.col(5) = unit;
  j.col(6) = d * unit;
  return j;
}

Covariance3 target_covariance(const Observation& observation, const SensorModel& model)
{
  const TargetJacobian j = target_jacobian(observation);
  const ErrorVector v = systematic_variances(model) + random_variances(model);
  return j * v.asDiagonal() * j.transpose();
}

Covariance3 difference_covariance(const Observation& a, const Observation& b, const SensorModel& model, bool same_fix)
{
  const TargetJacobian ja = target_jacobian(a);
  const TargetJacobian jb = target_jacobian(b);
  ErrorVector shared = systematic_variances(model);
  ErrorVector own = random_variances(model);
  if (same_fix)
  {
    // One observer position for both shots: its random error is common to the two as well.
    shared.head<3>() += own.head<3>();
    own.head<3>().setZero();
  }
  const TargetJacobian dj = jb - ja;
  return dj * shared.asDiagonal() * dj.transpose() + ja * own.asDiagonal() * ja.transpose() +
         jb * own.asDiagonal() * jb.transpose();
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

Accuracy accuracy(const Covariance3& enu)
{
  Accuracy a;
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(enu);
  // Eigen sorts eigenvalues increasingly; report the largest axis first.
  for (int i = 0; i < 3; ++i)
  {
    a.ellipsoid.semi_axes[i] = std::sqrt(std::max(0.0, eig.eigenvalues()[2 - i]));
    a.ellipsoid.axes_enu.col(i) = eig.eigenvectors().col(2 - i);
  }
  if (a.ellipsoid.axes_enu.determinant() < 0)
  {
    a.ellipsoid.axes_enu.col(2) = -a.ellipsoid.axes_enu.col(2);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> horizontal(enu.topLeftCorner<2, 2>());
  const std::array<double, 2> lh{horizontal.eigenvalues()[0], horizontal.eigenvalues()[1]};
  const std::array<double, 3> l3{eig.eigenvalues()[0], eig.eigenvalues()[1], eig.eigenvalues()[2]};
  const std::array<double, 1> lv{enu(2, 2)};
  a.cep50 = radius_holding(lh, 0.5);
  a.ce90 = radius_holding(lh, 0.9);
  a.le90 = radius_holding(lv, 0.9);
  a.sep50 = radius_holding(l3, 0.5);
  a.sep90 = radius_holding(l3, 0.9);
  return a;
}

} // namespace tnav

namespace tnav
{

InverseUncertainty inverse_uncertainty(const Vector3& delta_enu, const Covariance3& covariance)
{
  const auto sigma = [&covariance](const Vector3& gradient) {
    return std::sqrt(std::max(0.0, gradient.dot(covariance * gradient)));
  };
  const double e = delta_enu.x();
  const double n = delta_enu.y();
  const double u = delta_enu.z();
  const double h2 = e * e + n * n;
  const double h = std::sqrt(h2);
  const double s2 = h2 + u * u;
  const double s = std::sqrt(s2);
  const double nan = std::nan("");
  const double to_deg = 180 / std::numbers::pi;
  InverseUncertainty out;
  out.slant_range = s > 0 ? sigma(delta_enu / s) : nan;
  out.horizontal_range = h > 0 ? sigma(Vector3(e / h, n / h, 0)) : nan;
  out.height_difference = sigma(Vector3(0, 0, 1));
  out.azimuth = h > 0 ? to_deg * sigma(Vector3(n / h2, -e / h2, 0)) : nan;
  out.elevation = h > 0 ? to_deg * sigma(Vector3(-e * u / (s2 * h), -n * u / (s2 * h), h / s2)) : nan;
  return out;
}

} // namespace tnav
