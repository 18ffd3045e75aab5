#include <tnav/core/uncertainty.hpp>

#include <tnav/core/paper.hpp>

#include <GeographicLib/Math.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <span>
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

// The standard normal quantile: Acklam's rational approximation (relative error 1.2e-9), then two
// Halley steps on erfc, which take it to the last bits.
double normal_quantile(double p)
{
  static constexpr std::array<double, 6> a{-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
    1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr std::array<double, 5> b{-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
    6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr std::array<double, 6> c{-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
    -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static constexpr std::array<double, 4> d{
    7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x = 0;
  if (p < kLow || p > 1 - kLow)
  {
    const double q = std::sqrt(-2 * std::log(p < kLow ? p : 1 - p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    x = p < kLow ? x : -x;
  }
  else
  {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  for (int i = 0; i < 2; ++i)
  {
    const double e = 0.5 * std::erfc(-x / std::numbers::sqrt2) - p;
    const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(0.5 * x * x);
    x -= u / (1 + 0.5 * x * u);
  }
  return x;
}

// P(|x| < r) for x ~ N(0, diag(l1, l2[, l3])), l1 >= l2 >= l3 >= 0, and its first two derivatives.
struct Cdf
{
  double p = 0;
  double dp = 0;
  double d2p = 0;
};

// The radius holding a probability of a 2D or 3D Gaussian, for one set of variances (several
// probabilities share the nodes).
//
// Method. Write the two largest components in polar form, (z1, z2) = rho (cos t, sin t) with rho^2
// chi-square(2) and t uniform: |x|^2 = A(t) rho^2 + l3 z3^2, A(t) = l1 cos^2 t + l2 sin^2 t. For a
// fixed t the probability has a closed form (the expectation over z3 of 1 - exp(-(r^2 - l3 z3^2)
// / (2 A)), a Gaussian integral):
//   P(r | t) = erf(y) - exp(-r^2 / (2 A)) erf(sqrt(k) y) / sqrt(k),  y = r / sqrt(2 l3),
//   k = 1 - l3 / A in [0, 1] (l3 is the smallest variance),
// and dP/dr = (r / A) exp(-r^2 / (2 A)) erf(sqrt(k) y) / sqrt(k) (the erf(y) terms cancel). In 2D
// the same with l3 = 0: P(r | t) = 1 - exp(-r^2 / (2 A)). P(r) is the mean over t of an analytic
// function of period pi, so the trapezoid rule converges geometrically; the node count (8 or 16 to
// start) is doubled until the rule and its half agree to 1e-8 in probability, each doubling
// computing only the new nodes. A zero variance (below 1e-15 of the largest) lowers the dimension.
// The root is found by Halley's method from a scaled chi-square with the same first two moments
// (Wilson-Hilferty quantile), kept in a bracket: mostly two evaluations. The radius agrees with
// the rule of twice the nodes and a step to 1e-12 within 1.1e-10 (3D) and 6e-12 (2D) relative,
// over 2e5 covariances with axis ratios down to 1e-6.
class RadiusSolver
{
public:
  explicit RadiusSolver(std::span<const double> variances)
  {
    const std::size_t n = variances.size();
    for (std::size_t i = 0; i < n; ++i)
    {
      nan_ = nan_ || std::isnan(variances[i]);
      l_[i] = std::max(0.0, variances[i]);
    }
    std::sort(l_.begin(), l_.begin() + static_cast<std::ptrdiff_t>(n), std::greater<>());
    for (std::size_t i = 0; i < n; ++i)
    {
      sum_ += l_[i];
      sum_sq_ += l_[i] * l_[i];
      if (l_[i] > 1e-15 * l_[0])
      {
        dim_ = static_cast<int>(i) + 1;
      }
    }
    if (dim_ == 3)
    {
      inv_sqrt_2l3_ = 1 / std::sqrt(2 * l_[2]);
    }
  }

  [[nodiscard]] double radius(double probability)
  {
    if (nan_)
    {
      return std::nan("");
    }
    if (!(sum_ > 0))
    {
      return 0.0;
    }
    if (dim_ == 1)
    {
      return std::sqrt(l_[0]) * normal_quantile(0.5 * (1 + probability));
    }
    const double h = sum_ * sum_ / sum_sq_;
    const double g = sum_sq_ / sum_;
    const double z = normal_quantile(probability);
    const double wh = h * std::pow(std::max(0.0, 1 - 2 / (9 * h) + z * std::sqrt(2 / (9 * h))), 3);
    double r = std::sqrt(std::max(g * wh, 1e-6 * sum_));
    double lo = 0;
    double hi = 10 * std::sqrt(sum_);
    for (int i = 0; i < 60; ++i)
    {
      const Cdf c = cdf(r);
      const double f = c.p - probability;
      if (f == 0)
      {
        return r;
      }
      (f < 0 ? lo : hi) = r;
      double next = 0.5 * (lo + hi);
      // Halley's step converges cubically: after a step of e (relative) the error is about e^3,
      // so a step below 1e-5 leaves 1e-15 and needs no evaluation to confirm it.
      double converged = 1e-12;
      if (c.dp > 0)
      {
        const double newton = f / c.dp;
        const double halley = 1 - 0.5 * newton * c.d2p / c.dp;
        const bool cubic = halley > 0.5 && halley < 2;
        next = r - (cubic ? newton / halley : newton);
        if (!(next > lo && next < hi))
        {
          next = 0.5 * (lo + hi);
        }
        else if (cubic)
        {
          converged = 1e-5;
        }
      }
      if (std::abs(next - r) <= converged * r)
      {
        return next;
      }
      r = next;
    }
    return r;
  }

private:
  static constexpr int kMaxIntervals = 1024;

  // The weighted sums over nodes of the integrand and of what the derivatives need.
  struct Sums
  {
    double f = 0;
    double df = 0;
    double d2f = 0;
    double ia = 0;
  };

  // Adds node k's terms at radius r (r2 = r^2, y = r / sqrt(2 l3)) with weight w; returns its
  // weighted integrand.
  double add_node(int k, double w, double r, double r2, double y, Sums& s) const
  {
    const auto i = static_cast<std::size_t>(k);
    const double ia = inv_a_[i];
    if (ia == 0)
    {
      return 0; // A = 0: that direction holds all of its probability at any r > 0
    }
    const double x = 0.5 * r2 * ia;
    double f = 0;
    if (x < 745) // exp underflows to 0 beyond
    {
      f = std::exp(-x);
      if (dim_ == 3)
      {
        const double sk = sqrt_kappa_[i];
        const double a = sk * y;
        f *= a > 1e-6 ? std::erf(a) / sk : y * (2 / std::sqrt(std::numbers::pi)) * (1 - a * a / 3);
      }
    }
    s.f += w * f;
    s.df += w * r * ia * f;
    s.d2f += w * (ia - r2 * ia * ia) * f;
    s.ia += w * r * ia;
    return w * f;
  }

  Cdf cdf(double r)
  {
    if (n_ == 0)
    {
      // A first guess of the node count from the axis ratio (16 sufficed for every covariance of
      // a survey's shots; a doubling costs only the new nodes).
      n_ = l_[1] / l_[0] > 0.7 ? 8 : 16;
      for (int k = 0; k <= n_; ++k)
      {
        set_node(k);
      }
    }
    const double r2 = r * r;
    const double y = r * inv_sqrt_2l3_;
    // The rule of n_ intervals, and its even nodes: the rule of n_ / 2 intervals (the weights of
    // its end points are those of the finer rule).
    Sums all;
    double even = 0;
    for (int k = 0; k <= n_; ++k)
    {
      const double f = add_node(k, (k == 0 || k == n_) ? 0.5 : 1.0, r, r2, y, all);
      if (k % 2 == 0)
      {
        even += f;
      }
    }
    for (;;)
    {
      const double t_n = all.f / n_;
      const double t_half = even / (n_ / 2);
      if (std::abs(t_n - t_half) < 1e-8 || n_ >= kMaxIntervals)
      {
        Cdf out;
        out.p = (dim_ == 3 ? std::erf(y) : 1.0) - t_n;
        out.dp = all.df / n_;
        out.d2p = all.d2f / n_;
        if (dim_ == 3)
        {
          out.d2p += all.ia / n_ * (2 / std::sqrt(std::numbers::pi)) * std::exp(-y * y) * inv_sqrt_2l3_;
        }
        return out;
      }
      // Twice the nodes: node k becomes node 2k (the old rule is the new one's half), the odd
      // ones are new and are all that is computed.
      for (int k = n_; k >= 0; --k)
      {
        inv_a_[static_cast<std::size_t>(2 * k)] = inv_a_[static_cast<std::size_t>(k)];
        sqrt_kappa_[static_cast<std::size_t>(2 * k)] = sqrt_kappa_[static_cast<std::size_t>(k)];
      }
      n_ *= 2;
      even = all.f;
      for (int k = 1; k < n_; k += 2)
      {
        set_node(k);
        add_node(k, 1.0, r, r2, y, all);
      }
    }
  }

  // Node k of n_ at t = (pi / 2) k / n_.
  void set_node(int k)
  {
    static const std::array<double, kMaxIntervals + 1> cos2 = [] {
      std::array<double, kMaxIntervals + 1> out{};
      for (std::size_t i = 0; i < out.size(); ++i)
      {
        const double c = std::cos(0.5 * std::numbers::pi * static_cast<double>(i) / kMaxIntervals);
        out[i] = c * c;
      }
      return out;
    }();
    const double c2 = cos2[static_cast<std::size_t>(k * (kMaxIntervals / n_))];
    const double a = l_[0] * c2 + l_[1] * (1 - c2);
    const auto i = static_cast<std::size_t>(k);
    inv_a_[i] = a > 0 ? 1 / a : 0;
    sqrt_kappa_[i] = dim_ == 3 ? std::sqrt(std::max(0.0, 1 - l_[2] * inv_a_[i])) : 1.0;
  }

  std::array<double, 3> l_{0, 0, 0};
  double sum_ = 0;
  double sum_sq_ = 0;
  int dim_ = 0;
  bool nan_ = false;
  int n_ = 0;
  double inv_sqrt_2l3_ = 0;
  // Filled up to n_ as nodes are added (uninitialised beyond: 16 KiB a solver).
  std::array<double, kMaxIntervals + 1> inv_a_;
  std::array<double, kMaxIntervals + 1> sqrt_kappa_;
};

void check_radius_arguments(std::span<const double> variances, double probability)
{
  if (!(probability > 0 && probability < 1))
  {
    throw std::invalid_argument("radius_holding: probability must be in (0, 1)");
  }
  if (variances.empty() || variances.size() > 3)
  {
    throw std::invalid_argument("radius_holding: 1 to 3 variances");
  }
}

} // namespace

SensorModel SensorModel::paper()
{
  SensorModel m;
  m.east.bias = paper::position_error_m;
  m.north.bias = paper::position_error_m;
  m.heading.bias = paper::heading_error_deg;
  m.pitch.bias = paper::pitch_error_deg;
  m.range.proportional.bias = paper::range_scale_error;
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

double radius_holding(std::span<const double> variances, double probability)
{
  check_radius_arguments(variances, probability);
  RadiusSolver solver(variances);
  return solver.radius(probability);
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
  RadiusSolver circle(lh);
  a.cep50 = circle.radius(0.5);
  a.ce90 = circle.radius(0.9);
  a.le90 = radius_holding(lv, 0.9);
  RadiusSolver sphere(l3);
  a.sep50 = sphere.radius(0.5);
  a.sep90 = sphere.radius(0.9);
  return a;
}

TargetFigures target_figures(const Covariance3& enu)
{
  // Eigenvalues only: the 2x2 in closed form, the 3x3 by Eigen's QR (its closed form loses the
  // small eigenvalues' relative accuracy).
  const double a = enu(0, 0);
  const double b = enu(0, 1);
  const double d = enu(1, 1);
  const double mean = 0.5 * (a + d);
  const double radius = std::hypot(0.5 * (a - d), b);
  const std::array<double, 2> lh{mean + radius, std::max(0.0, mean - radius)};
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(enu, Eigen::EigenvaluesOnly);
  const std::array<double, 3> l3{eig.eigenvalues()[0], eig.eigenvalues()[1], eig.eigenvalues()[2]};
  const std::array<double, 1> lv{enu(2, 2)};
  TargetFigures f;
  RadiusSolver circle(lh);
  f.ce90 = circle.radius(0.9);
  f.le90 = radius_holding(lv, 0.9);
  RadiusSolver sphere(l3);
  f.sep50 = sphere.radius(0.5);
  return f;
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
