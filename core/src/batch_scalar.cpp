// The scalar fallback of the batch kernel: the method of core/include/tnav/core/batch.hpp, step
// for step as batch_simd.cpp, with libm's sines and arc tangents through GeographicLib's
// degree-exact Math::sincosd and Math::atan2d. tests/core/batch_test.cpp holds both to 1e-8 m of
// GeographicLib's LocalCartesian and Geocentric.

#include "batch_kernel.hpp"

#include <GeographicLib/Math.hpp>

#include <cmath>
#include <limits>

namespace tnav::detail
{
namespace
{

struct SinCos
{
  double s = 0;
  double c = 0;
};

SinCos sincosd(double x)
{
  SinCos out;
  GeographicLib::Math::sincosd(x, out.s, out.c);
  return out;
}

bool finite(double a, double b, double c)
{
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void covariance(const CovarianceModel& m, const SinCos& hd, const SinCos& pt, double range, bool bad,
  const KernelCov& cov, std::size_t i)
{
  if (bad)
  {
    cov.ee[i] = cov.en[i] = cov.eu[i] = cov.nn[i] = cov.nu[i] = cov.uu[i] = kNaN;
    return;
  }
  const double ue = pt.c * hd.s;
  const double un = pt.c * hd.c;
  const double uu = pt.s;
  const double he = range * un;
  const double hn = -range * ue;
  const double pe = -range * pt.s * hd.s;
  const double pn = -range * pt.s * hd.c;
  const double pu = range * pt.c;
  const double vd = m.range_constant + m.range_proportional * range * range;
  cov.ee[i] = m.heading * he * he + m.pitch * pe * pe + vd * ue * ue + m.east;
  cov.en[i] = m.heading * he * hn + m.pitch * pe * pn + vd * ue * un;
  cov.eu[i] = m.pitch * pe * pu + vd * ue * uu;
  cov.nn[i] = m.heading * hn * hn + m.pitch * pn * pn + vd * un * un + m.north;
  cov.nu[i] = m.pitch * pn * pu + vd * un * uu;
  cov.uu[i] = m.pitch * pu * pu + vd * uu * uu + m.up;
}

void unit(double c, double s, double& cu, double& su)
{
  const double inv = 1 / std::sqrt(c * c + s * s);
  cu = c * inv;
  su = s * inv;
}

void bowring_step(double p, double z, double cb, double sb, double& num, double& den)
{
  num = z + kEp2B * sb * sb * sb;
  den = p - kE2A * cb * cb * cb;
}

void one(const KernelJob& job, std::size_t i)
{
  const KernelIn& in = job.in;
  const double range = in.range[i];
  const SinCos hd = sincosd(in.heading[i]);
  const SinCos pt = sincosd(in.pitch[i]);
  const bool bad_los = !finite(in.heading[i], in.pitch[i], range);
  if (job.cov != nullptr)
  {
    covariance(*job.model, hd, pt, range, bad_los, *job.cov, i);
  }
  if (job.out == nullptr)
  {
    return;
  }
  const KernelOut& out = *job.out;
  const double h = in.h[i];
  if (bad_los || !finite(in.lat[i], in.lon[i], h))
  {
    out.lat[i] = out.lon[i] = out.h[i] = out.ecef_x[i] = out.ecef_y[i] = out.ecef_z[i] = kNaN;
    out.east[i] = out.north[i] = out.up[i] = kNaN;
    return;
  }
  const double horizontal = range * pt.c;
  const double le = horizontal * hd.s;
  const double ln = horizontal * hd.c;
  const double lu = range * pt.s;

  const SinCos la = sincosd(in.lat[i]);
  const SinCos lo = sincosd(in.lon[i]);
  // N = a + (N - a), N - a = a e^2 sin^2 lat / (w (1 + w)): as batch_simd.cpp.
  const double s2 = la.s * la.s;
  const double w = std::sqrt(1 - kWgs84E2 * s2);
  const double n_minus_a = kE2A * s2 / (w * w + w);
  const double rt = (kWgs84A + (n_minus_a + h)) * la.c + (lu * la.c - ln * la.s);
  const double x = rt * lo.c - le * lo.s;
  const double y = rt * lo.s + le * lo.c;
  const double nz = kWgs84A * (1 - kWgs84E2) + (n_minus_a * (1 - kWgs84E2) + h);
  const double z = nz * la.s + (ln * la.c + lu * la.s);

  const double p = std::sqrt(x * x + y * y);
  double cb = 0;
  double sb = 0;
  unit((1 - kWgs84F) * p, z, cb, sb);
  double num = 0;
  double den = 0;
  bowring_step(p, z, cb, sb, num, den);
  unit(den, (1 - kWgs84F) * num, cb, sb);
  bowring_step(p, z, cb, sb, num, den);
  // One Newton step on the norm of the foot point's (cos beta, sin beta), as batch_simd.cpp.
  const double fix = 1 + 0.5 * (1 - sb * sb - cb * cb);
  cb *= fix;
  sb *= fix;
  double cphi = 0;
  double sphi = 0;
  unit(den, num, cphi, sphi);

  out.lat[i] = GeographicLib::Math::atan2d(num, den);
  out.lon[i] = GeographicLib::Math::atan2d(y, x);
  out.h[i] = (p - kWgs84A * cb) * cphi + (z - kWgs84B * sb) * sphi;
  out.ecef_x[i] = x;
  out.ecef_y[i] = y;
  out.ecef_z[i] = z;
  out.east[i] = le;
  out.north[i] = ln;
  out.up[i] = lu;
}

} // namespace

void run_scalar_kernel(const KernelJob& job)
{
  for (std::size_t i = 0; i < job.n; ++i)
  {
    one(job, i);
  }
}

} // namespace tnav::detail
