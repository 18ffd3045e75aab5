// The SIMD batch kernel (method in core/include/tnav/core/batch.hpp). Highway compiles this file
// once per instruction set (foreach_target.h re-includes it with HWY_TARGET set; each pass gets its
// own target attributes, so no -m flag and no -ffast-math is needed or used) and
// HWY_DYNAMIC_DISPATCH picks the best one the CPU has at run time. Sines, cosines and arc tangents
// are Highway's contrib/math (Sin and Atan, 3 ulp; cosines from the sines); atan2 is composed
// from Atan.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "batch_simd.cpp"
#include <hwy/foreach_target.h> // IWYU pragma: keep

#include <hwy/highway.h>

#include <hwy/contrib/math/math-inl.h>

#include "batch_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

HWY_BEFORE_NAMESPACE();
namespace tnav::detail::HWY_NAMESPACE
{
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;

struct SinCos
{
  V s;
  V c;
};

// Sine and cosine of x degrees, degree-exact like GeographicLib's Math::sincosd: x - 90 q is
// exact, so multiples of 90 give exactly 0 and +-1 and the argument of Sin and Cos stays in
// [-pi/4, pi/4], where Highway's polynomials are most accurate.
HWY_INLINE SinCos sincosd(D d, V x)
{
  const V q = hn::Round(hn::Mul(x, hn::Set(d, 1.0 / 90)));
  const V r = hn::Mul(hn::NegMulAdd(q, hn::Set(d, 90.0), x), hn::Set(d, std::numbers::pi / 180));
  const V s = hn::Sin(d, r);
  // cos r from sin r: exact 1 at r = 0 (Highway's Cos(0) is 2 ulp below 1, which put the equator
  // 2e-9 m inside the ellipsoid), within 2 ulp elsewhere on [-pi/4, pi/4] where cos r >= 0.7,
  // and one square root is cheaper than a second polynomial.
  const V one = hn::Set(d, 1.0);
  const V c = hn::Sqrt(hn::Mul(hn::Sub(one, s), hn::Add(one, s)));
  // q mod 4, in [0, 4), computed in doubles (exact for |q| < 2^53).
  const V quadrant = hn::NegMulAdd(hn::Floor(hn::Mul(q, hn::Set(d, 0.25))), hn::Set(d, 4.0), q);
  const auto is1 = hn::Eq(quadrant, hn::Set(d, 1.0));
  const auto is2 = hn::Eq(quadrant, hn::Set(d, 2.0));
  const auto is3 = hn::Eq(quadrant, hn::Set(d, 3.0));
  const auto odd = hn::Or(is1, is3);
  const V minus = hn::Set(d, -0.0);
  V sin_x = hn::IfThenElse(odd, c, s);
  V cos_x = hn::IfThenElse(odd, s, c);
  sin_x = hn::Xor(sin_x, hn::IfThenElseZero(hn::Or(is2, is3), minus));
  cos_x = hn::Xor(cos_x, hn::IfThenElseZero(hn::Or(is1, is2), minus));
  // As GeographicLib: a zero sine takes the sign of x, a zero cosine is +0.
  sin_x = hn::IfThenElse(hn::Eq(sin_x, hn::Zero(d)), hn::CopySign(sin_x, x), sin_x);
  cos_x = hn::Add(cos_x, hn::Zero(d));
  return {sin_x, cos_x};
}

// atan2(y, x) in degrees, in [-180, 180], with std::atan2's signs of zero. The octant is reduced
// first, so Atan sees [0, 1] and the quadrant is added in degrees: no pi - a in radians to round.
HWY_INLINE V atan2d(D d, V y, V x)
{
  const V ax = hn::Abs(x);
  const V ay = hn::Abs(y);
  const auto swap = hn::Gt(ay, ax);
  const V lo = hn::IfThenElse(swap, ax, ay);
  const V hi = hn::IfThenElse(swap, ay, ax);
  // 0 / 0 at the origin: the angle is 0 (then 180 or the sign of y), as std::atan2 gives.
  const V t = hn::IfThenZeroElse(hn::Eq(hi, hn::Zero(d)), hn::Div(lo, hi));
  V deg = hn::Mul(hn::Atan(d, t), hn::Set(d, 180 / std::numbers::pi));
  deg = hn::IfThenElse(swap, hn::Sub(hn::Set(d, 90.0), deg), deg);
  const auto x_negative = hn::Lt(hn::CopySign(hn::Set(d, 1.0), x), hn::Zero(d)); // sign bit, -0 too
  deg = hn::IfThenElse(x_negative, hn::Sub(hn::Set(d, 180.0), deg), deg);
  return hn::CopySign(deg, y);
}

// The rare lanes whose angle is too large for the exact reduction of sincosd.
HWY_NOINLINE V reduce_large(D d, V x)
{
  HWY_ALIGN double lanes[hn::MaxLanes(D())];
  hn::Store(x, d, lanes);
  for (std::size_t i = 0; i < hn::Lanes(d); ++i)
  {
    if (std::abs(lanes[i]) > kExactReductionLimit)
    {
      lanes[i] = std::remainder(lanes[i], 360.0);
    }
  }
  return hn::Load(d, lanes);
}

HWY_INLINE V finite_or_nan(D d, hn::Mask<D> bad, V v)
{
  return hn::IfThenElse(bad, hn::Set(d, std::numeric_limits<double>::quiet_NaN()), v);
}

// J Sigma J^T (uncertainty.hpp): position variances on the diagonal, plus the heading, pitch and
// range columns of the Jacobian, each an outer product scaled by its variance.
HWY_INLINE void covariance(D d, const CovarianceModel& m, const SinCos& hd, const SinCos& pt, V range, hn::Mask<D> bad,
  const KernelCov& cov, std::size_t i)
{
  const V ue = hn::Mul(pt.c, hd.s); // unit line of sight
  const V un = hn::Mul(pt.c, hd.c);
  const V uu = pt.s;
  const V he = hn::Mul(range, un); // d los / d heading = d [cos p cos H, -cos p sin H, 0]
  const V hn_ = hn::Neg(hn::Mul(range, ue));
  const V ps = hn::Mul(range, pt.s); // d los / d pitch = d [-sin p sin H, -sin p cos H, cos p]
  const V pe = hn::Neg(hn::Mul(ps, hd.s));
  const V pn = hn::Neg(hn::Mul(ps, hd.c));
  const V pu = hn::Mul(range, pt.c);
  const V vh = hn::Set(d, m.heading);
  const V vp = hn::Set(d, m.pitch);
  const V vd = hn::MulAdd(hn::Mul(range, range), hn::Set(d, m.range_proportional), hn::Set(d, m.range_constant));
  const auto term = [&](V a_h, V b_h, V a_p, V b_p, V a_u, V b_u, V diagonal) {
    return hn::MulAdd(hn::Mul(vh, a_h), b_h, hn::MulAdd(hn::Mul(vp, a_p), b_p, hn::MulAdd(hn::Mul(vd, a_u), b_u, diagonal)));
  };
  const V zero = hn::Zero(d);
  hn::StoreU(finite_or_nan(d, bad, term(he, he, pe, pe, ue, ue, hn::Set(d, m.east))), d, cov.ee + i);
  hn::StoreU(finite_or_nan(d, bad, term(he, hn_, pe, pn, ue, un, zero)), d, cov.en + i);
  hn::StoreU(finite_or_nan(d, bad, hn::MulAdd(hn::Mul(vp, pe), pu, hn::Mul(hn::Mul(vd, ue), uu))), d, cov.eu + i);
  hn::StoreU(finite_or_nan(d, bad, term(hn_, hn_, pn, pn, un, un, hn::Set(d, m.north))), d, cov.nn + i);
  hn::StoreU(finite_or_nan(d, bad, hn::MulAdd(hn::Mul(vp, pn), pu, hn::Mul(hn::Mul(vd, un), uu))), d, cov.nu + i);
  hn::StoreU(finite_or_nan(d, bad, hn::MulAdd(hn::Mul(vp, pu), pu, hn::MulAdd(hn::Mul(vd, uu), uu, hn::Set(d, m.up)))),
    d, cov.uu + i);
}

// The forward half for one vector of observations, from in.* + i: the covariance to cov->* + i,
// and the line of sight and target ECEF to out->* + i.
HWY_INLINE void forward_vector(D d, const KernelJob& job, std::size_t i)
{
  const KernelIn& in = job.in;
  V heading = hn::LoadU(d, in.heading + i);
  V pitch = hn::LoadU(d, in.pitch + i);
  const V range = hn::LoadU(d, in.range + i);
  const bool positions = job.out != nullptr;
  V lat = positions ? hn::LoadU(d, in.lat + i) : hn::Zero(d);
  V lon = positions ? hn::LoadU(d, in.lon + i) : hn::Zero(d);
  const V h = positions ? hn::LoadU(d, in.h + i) : hn::Zero(d);

  const V largest = hn::Max(hn::Max(hn::Abs(lat), hn::Abs(lon)), hn::Max(hn::Abs(heading), hn::Abs(pitch)));
  if (HWY_UNLIKELY(!hn::AllFalse(d, hn::Gt(largest, hn::Set(d, kExactReductionLimit)))))
  {
    lat = reduce_large(d, lat);
    lon = reduce_large(d, lon);
    heading = reduce_large(d, heading);
    pitch = reduce_large(d, pitch);
  }
  const SinCos hd = sincosd(d, heading);
  const SinCos pt = sincosd(d, pitch);
  const auto bad_los = hn::Not(hn::And(hn::And(hn::IsFinite(heading), hn::IsFinite(pitch)), hn::IsFinite(range)));
  if (job.cov != nullptr)
  {
    covariance(d, *job.model, hd, pt, range, bad_los, *job.cov, i);
  }
  if (!positions)
  {
    return;
  }
  const KernelOut& out = *job.out;
  const auto bad = hn::Or(bad_los, hn::Not(hn::And(hn::And(hn::IsFinite(lat), hn::IsFinite(lon)), hn::IsFinite(h))));

  // Line of sight in the observer's ENU frame.
  const V horizontal = hn::Mul(range, pt.c);
  const V le = hn::Mul(horizontal, hd.s);
  const V ln = hn::Mul(horizontal, hd.c);
  const V lu = hn::Mul(range, pt.s);

  // Observer ECEF (eq. 13) and target ECEF = observer + R los, R's columns east, north, up.
  const SinCos la = sincosd(d, lat);
  const SinCos lo = sincosd(d, lon);
  // The prime-vertical radius N = a / w, w = sqrt(1 - e^2 sin^2 lat), as a + (N - a) with
  // N - a = a e^2 sin^2 lat / (w (1 + w)) (at most 21 km, so its rounding is picometres): N + h
  // then carries one rounding of a 6e6 m number instead of the three of a / w.
  const V s2 = hn::Mul(la.s, la.s);
  const V w = hn::Sqrt(hn::NegMulAdd(hn::Set(d, kWgs84E2), s2, hn::Set(d, 1.0)));
  const V n_minus_a = hn::Div(hn::Mul(hn::Set(d, kE2A), s2), hn::MulAdd(w, w, w));
  // Distance from the axis of the observer plus the part of the line of sight along it:
  // x = (r + t) cos lon - e sin lon, y = (r + t) sin lon + e cos lon, t = up cos lat - north sin lat.
  const V r = hn::Mul(hn::Add(hn::Set(d, kWgs84A), hn::Add(n_minus_a, h)), la.c);
  const V rt = hn::Add(r, hn::MulSub(lu, la.c, hn::Mul(ln, la.s)));
  const V x = hn::MulSub(rt, lo.c, hn::Mul(le, lo.s));
  const V y = hn::MulAdd(rt, lo.s, hn::Mul(le, lo.c));
  // N (1 - e^2) + h = a (1 - e^2) + ((N - a)(1 - e^2) + h), the same way.
  const V nz = hn::Add(hn::Set(d, kWgs84A * (1 - kWgs84E2)), hn::MulAdd(n_minus_a, hn::Set(d, 1 - kWgs84E2), h));
  const V z = hn::MulAdd(nz, la.s, hn::MulAdd(ln, la.c, hn::Mul(lu, la.s)));

  hn::StoreU(finite_or_nan(d, bad, x), d, out.ecef_x + i);
  hn::StoreU(finite_or_nan(d, bad, y), d, out.ecef_y + i);
  hn::StoreU(finite_or_nan(d, bad, z), d, out.ecef_z + i);
  hn::StoreU(finite_or_nan(d, bad, le), d, out.east + i);
  hn::StoreU(finite_or_nan(d, bad, ln), d, out.north + i);
  hn::StoreU(finite_or_nan(d, bad, lu), d, out.up + i);
}

// ECEF -> geodetic of one vector of targets, from out.ecef_* + i (NaN for a non-finite input) to
// out.lat, lon, h + i: Bowring's iteration twice from the geocentric start (batch.hpp).
HWY_INLINE void reverse_vector(D d, const KernelOut& out, std::size_t i)
{
  const V x = hn::LoadU(d, out.ecef_x + i);
  const V y = hn::LoadU(d, out.ecef_y + i);
  const V z = hn::LoadU(d, out.ecef_z + i);
  const auto bad = hn::Or(hn::Or(hn::IsNaN(x), hn::IsNaN(y)), hn::IsNaN(z));
  const V p = hn::Sqrt(hn::MulAdd(x, x, hn::Mul(y, y)));
  const V one_minus_f = hn::Set(d, 1 - kWgs84F);
  const auto unit = [&](V c, V s, V& cu, V& su) {
    const V inv = hn::Div(hn::Set(d, 1.0), hn::Sqrt(hn::MulAdd(c, c, hn::Mul(s, s))));
    cu = hn::Mul(c, inv);
    su = hn::Mul(s, inv);
  };
  const auto step = [&](V cb, V sb, V& num, V& den) {
    num = hn::MulAdd(hn::Mul(hn::Set(d, kEp2B), sb), hn::Mul(sb, sb), z);
    den = hn::NegMulAdd(hn::Mul(hn::Set(d, kE2A), cb), hn::Mul(cb, cb), p);
  };
  V cb;
  V sb;
  unit(hn::Mul(one_minus_f, p), z, cb, sb);
  V num;
  V den;
  step(cb, sb, num, den);
  unit(den, hn::Mul(one_minus_f, num), cb, sb);
  step(cb, sb, num, den);
  // The foot point (a cos beta, b sin beta) enters the height at full size, so a normalisation
  // error of 2 ulp in (cos beta, sin beta) would be 1.4e-9 m: one Newton step on the norm
  // brings it below 1 ulp.
  const V norm_error = hn::NegMulAdd(cb, cb, hn::NegMulAdd(sb, sb, hn::Set(d, 1.0)));
  const V fix = hn::MulAdd(norm_error, hn::Set(d, 0.5), hn::Set(d, 1.0));
  cb = hn::Mul(cb, fix);
  sb = hn::Mul(sb, fix);
  V cphi;
  V sphi;
  unit(den, num, cphi, sphi);
  const V height = hn::MulAdd(hn::NegMulAdd(hn::Set(d, kWgs84A), cb, p), cphi,
    hn::Mul(hn::NegMulAdd(hn::Set(d, kWgs84B), sb, z), sphi));
  hn::StoreU(finite_or_nan(d, bad, atan2d(d, num, den)), d, out.lat + i);
  hn::StoreU(finite_or_nan(d, bad, atan2d(d, y, x)), d, out.lon + i);
  hn::StoreU(finite_or_nan(d, bad, height), d, out.h + i);
}

// `count` (a multiple of the vector size) observations from index 0 of the job's arrays, in
// blocks: first the forward half (sines, ECEF, covariance) of a block, then the ECEF -> geodetic
// half, which reads the ECEF just written while it is in the first-level cache. Two shorter
// dependency chains per loop let the CPU overlap more iterations than one long one did.
void run_vectors(D d, const KernelJob& job, std::size_t count)
{
  const std::size_t lanes = hn::Lanes(d);
  constexpr std::size_t kBlock = 256; // 9 output columns of 256 doubles: 18 KiB
  for (std::size_t begin = 0; begin < count; begin += kBlock)
  {
    const std::size_t end = std::min(count, begin + kBlock);
    for (std::size_t i = begin; i < end; i += lanes)
    {
      forward_vector(d, job, i);
    }
    if (job.out != nullptr)
    {
      for (std::size_t i = begin; i < end; i += lanes)
      {
        reverse_vector(d, *job.out, i);
      }
    }
  }
}

void Kernel(const KernelJob& job)
{
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  const std::size_t i = job.n - job.n % lanes;
  run_vectors(d, job, i);
  if (i == job.n)
  {
    return;
  }
  // The last partial vector: through padded copies, computed lane for lane exactly as a full one
  // (every operation is lane-wise), so results do not depend on where a chunk ends.
  constexpr std::size_t kMax = hn::MaxLanes(D());
  const std::size_t rest = job.n - i;
  HWY_ALIGN double in_buf[6][kMax] = {};
  HWY_ALIGN double out_buf[15][kMax] = {};
  const double* const in_src[6] = {job.in.lat, job.in.lon, job.in.h, job.in.heading, job.in.pitch, job.in.range};
  for (std::size_t k = 0; k < 6; ++k)
  {
    if (in_src[k] != nullptr)
    {
      std::memcpy(in_buf[k], in_src[k] + i, rest * sizeof(double));
    }
  }
  KernelOut out_tail{out_buf[0], out_buf[1], out_buf[2], out_buf[3], out_buf[4], out_buf[5], out_buf[6], out_buf[7],
    out_buf[8]};
  KernelCov cov_tail{out_buf[9], out_buf[10], out_buf[11], out_buf[12], out_buf[13], out_buf[14]};
  KernelJob tail{{in_buf[0], in_buf[1], in_buf[2], in_buf[3], in_buf[4], in_buf[5]},
    job.out != nullptr ? &out_tail : nullptr, job.model, job.cov != nullptr ? &cov_tail : nullptr, lanes};
  run_vectors(d, tail, lanes);
  const auto copy_out = [&](double* dst, const double* src) {
    if (dst != nullptr)
    {
      std::memcpy(dst + i, src, rest * sizeof(double));
    }
  };
  if (job.out != nullptr)
  {
    double* const dst[9] = {job.out->lat, job.out->lon, job.out->h, job.out->ecef_x, job.out->ecef_y, job.out->ecef_z,
      job.out->east, job.out->north, job.out->up};
    for (std::size_t k = 0; k < 9; ++k)
    {
      copy_out(dst[k], out_buf[k]);
    }
  }
  if (job.cov != nullptr)
  {
    double* const dst[6] = {job.cov->ee, job.cov->en, job.cov->eu, job.cov->nn, job.cov->nu, job.cov->uu};
    for (std::size_t k = 0; k < 6; ++k)
    {
      copy_out(dst[k], out_buf[9 + k]);
    }
  }
}

const char* Target()
{
  return hwy::TargetName(HWY_TARGET);
}

} // namespace tnav::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace tnav::detail
{

HWY_EXPORT(Kernel);
HWY_EXPORT(Target);

void run_simd_kernel(const KernelJob& job)
{
  HWY_DYNAMIC_DISPATCH(Kernel)(job);
}

const char* simd_target()
{
  return HWY_DYNAMIC_DISPATCH(Target)();
}

} // namespace tnav::detail
#endif
