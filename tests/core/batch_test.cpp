// The batch kernel (batch.hpp): every SIMD instruction set this CPU has and the scalar fallback,
// against GeographicLib (LocalCartesian for observation -> target, Geocentric::Reverse for the
// ECEF -> geodetic step) on poles, the antimeridian, heights -100 m .. 10 km and pitch +-90; NaN
// propagation; independence from the thread split; the array-of-structures path; the covariance
// against target_covariance.

#include <tnav/core/batch.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/uncertainty.hpp>

#include "../../core/src/batch_kernel.hpp"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/Math.hpp>

#include <hwy/targets.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace
{

using tnav::BatchKernel;
using tnav::BatchOptions;
using tnav::Observation;

// The bound of batch.hpp, in metres.
constexpr double kTolerance = 1e-8;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One kernel to test: the scalar fallback, or the SIMD kernel forced onto one Highway target.
struct Variant
{
  std::string name;
  BatchKernel kernel = BatchKernel::simd;
  int64_t target = 0;
};

std::vector<Variant> variants()
{
  std::vector<Variant> v{{"scalar", BatchKernel::scalar, 0}};
  for (const int64_t target : hwy::SupportedAndGeneratedTargets())
  {
    v.push_back({std::string("simd ") + hwy::TargetName(target), BatchKernel::simd, target});
  }
  return v;
}

// Makes the SIMD kernel run on one target for the lifetime of the object.
class ForceTarget
{
public:
  explicit ForceTarget(const Variant& v)
  {
    if (v.target != 0)
    {
      hwy::SetSupportedTargetsForTest(v.target);
    }
  }
  ~ForceTarget() { hwy::SetSupportedTargetsForTest(0); }
  ForceTarget(const ForceTarget&) = delete;
  ForceTarget& operator=(const ForceTarget&) = delete;
};

// Columns owned by the test.
struct Batch
{
  explicit Batch(const std::vector<Observation>& obs)
  {
    for (const Observation& o : obs)
    {
      lat.push_back(o.observer.lat);
      lon.push_back(o.observer.lon);
      h.push_back(o.observer.h);
      heading.push_back(o.attitude.heading);
      pitch.push_back(o.attitude.pitch);
      range.push_back(o.range);
    }
    for (auto* col : {&t_lat, &t_lon, &t_h, &x, &y, &z, &e, &n, &u, &ee, &en, &eu, &nn, &nu, &uu})
    {
      col->assign(obs.size(), -1);
    }
  }
  [[nodiscard]] tnav::ObservationColumns in() const { return {lat, lon, h, heading, pitch, range}; }
  [[nodiscard]] tnav::TargetColumns out() { return {t_lat, t_lon, t_h, x, y, z, e, n, u}; }
  [[nodiscard]] tnav::CovarianceColumns cov() { return {ee, en, eu, nn, nu, uu}; }

  std::vector<double> lat, lon, h, heading, pitch, range;
  std::vector<double> t_lat, t_lon, t_h, x, y, z, e, n, u;
  std::vector<double> ee, en, eu, nn, nu, uu;
};

// The observations the bound is claimed for: anywhere on Earth, with the poles, the antimeridian,
// the extreme heights and pitches over-represented and their exact end points included.
std::vector<Observation> domain(std::size_t count, unsigned seed)
{
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const auto pick = [&](std::initializer_list<double> values) {
    return *(values.begin() + static_cast<std::ptrdiff_t>(u(rng) * static_cast<double>(values.size())));
  };
  std::vector<Observation> v;
  for (std::size_t i = 0; i < count; ++i)
  {
    Observation o;
    switch (i % 5)
    {
    case 0: // anywhere
      o.observer = {180 * u(rng) - 90, 540 * u(rng) - 180, -100 + 10100 * u(rng)};
      break;
    case 1: // near and at the poles
      o.observer = {pick({90, -90, 90 - 0.01 * u(rng), -90 + 0.01 * u(rng), 89 + u(rng)}), 360 * u(rng) - 180,
        -100 + 10100 * u(rng)};
      break;
    case 2: // across the antimeridian
      o.observer = {180 * u(rng) - 90, pick({180, -180, 180 - 0.01 * u(rng), -180 + 0.01 * u(rng), 359.99}),
        pick({-100, 10000, -100 + 10100 * u(rng)})};
      break;
    case 3: // extreme heights
      o.observer = {180 * u(rng) - 90, 360 * u(rng) - 180, pick({-100, 10000, 0})};
      break;
    default: // exact angles
      o.observer = {pick({0, 45, -45, 30, 60, 89.999999}), pick({0, 90, -90, 45, 126}), -100 + 10100 * u(rng)};
      break;
    }
    const double pitch = i % 7 == 0 ? pick({90, -90, 89.9999, -89.9999, 0}) : 180 * u(rng) - 90;
    const double heading = i % 11 == 0 ? pick({0, 90, 180, 270, 360, -90, 720.5}) : 360 * u(rng);
    // Laser ranges from 0.1 m to 50 km, most below 5 km.
    const double range = i % 3 == 0 ? 0.1 + 50000 * u(rng) : 0.1 + 5000 * u(rng);
    o.attitude = {heading, pitch, 0};
    o.range = range;
    v.push_back(o);
  }
  return v;
}

constexpr double kDegree = std::numbers::pi / 180;

// Distance (metres) between two geodetic points a few nanometres apart: north and east through the
// meridian and prime-vertical radii at `lat`, and the height difference.
double distance(double lat, double lon, double h, double lat2, double lon2, double h2)
{
  const double a = GeographicLib::Constants::WGS84_a();
  const double f = GeographicLib::Constants::WGS84_f();
  const double e2 = f * (2 - f);
  const double s = std::sin(lat * kDegree);
  const double w2 = 1 - e2 * s * s;
  const double n = a / std::sqrt(w2);
  const double m = n * (1 - e2) / w2;
  const double north = (lat2 - lat) * kDegree * (m + h);
  const double east = std::remainder(lon2 - lon, 360.0) * kDegree * (n + h) * std::cos(lat * kDegree);
  return std::sqrt(north * north + east * east + (h2 - h) * (h2 - h));
}

// GeographicLib's answer for one observation.
struct Reference
{
  double lat = 0;
  double lon = 0;
  double h = 0;
  double ecef[3] = {0, 0, 0};
  double enu[3] = {0, 0, 0};
};

Reference reference(const Observation& o)
{
  double sh = 0;
  double ch = 0;
  double sp = 0;
  double cp = 0;
  GeographicLib::Math::sincosd(o.attitude.heading, sh, ch);
  GeographicLib::Math::sincosd(o.attitude.pitch, sp, cp);
  Reference r;
  r.enu[0] = o.range * cp * sh;
  r.enu[1] = o.range * cp * ch;
  r.enu[2] = o.range * sp;
  const GeographicLib::LocalCartesian lc(o.observer.lat, o.observer.lon, o.observer.h);
  lc.Reverse(r.enu[0], r.enu[1], r.enu[2], r.lat, r.lon, r.h);
  std::vector<double> rot(9);
  double x0 = 0;
  double y0 = 0;
  double z0 = 0;
  GeographicLib::Geocentric::WGS84().Forward(o.observer.lat, o.observer.lon, o.observer.h, x0, y0, z0, rot);
  const double origin[3] = {x0, y0, z0};
  for (int k = 0; k < 3; ++k)
  {
    r.ecef[k] = origin[k] + rot[3 * k] * r.enu[0] + rot[3 * k + 1] * r.enu[1] + rot[3 * k + 2] * r.enu[2];
  }
  return r;
}

double ecef_error(const Batch& b, std::size_t i, const double* ecef)
{
  return std::hypot(b.x[i] - ecef[0], b.y[i] - ecef[1], b.z[i] - ecef[2]);
}

TEST(BatchKernel, ConstantsAreGeographicLibs)
{
  EXPECT_EQ(tnav::detail::kWgs84A, GeographicLib::Constants::WGS84_a());
  EXPECT_EQ(tnav::detail::kWgs84F, GeographicLib::Constants::WGS84_f());
}

TEST(BatchKernel, HasASimdTarget)
{
  EXPECT_FALSE(tnav::simd_target_name().empty());
  EXPECT_GE(variants().size(), 2U);
}

TEST(BatchKernel, AgreesWithLocalCartesianOnTheWholeDomain)
{
  const std::vector<Observation> obs = domain(200'000, 2026);
  std::vector<Reference> ref;
  ref.reserve(obs.size());
  for (const Observation& o : obs)
  {
    ref.push_back(reference(o));
  }
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch b(obs);
    tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
    double worst_geodetic = 0;
    double worst_ecef = 0;
    double worst_enu = 0;
    std::size_t worst_i = 0;
    for (std::size_t i = 0; i < obs.size(); ++i)
    {
      const Reference& r = ref[i];
      const double err = distance(r.lat, r.lon, r.h, b.t_lat[i], b.t_lon[i], b.t_h[i]);
      if (!(err <= worst_geodetic))
      {
        worst_geodetic = err;
        worst_i = i;
      }
      worst_ecef = std::max(worst_ecef, ecef_error(b, i, r.ecef));
      worst_enu = std::max(worst_enu, std::hypot(b.e[i] - r.enu[0], b.n[i] - r.enu[1], b.u[i] - r.enu[2]));
    }
    const Observation& w = obs[worst_i];
    if (std::getenv("TNAV_BATCH_DEBUG") != nullptr)
    {
      const Reference& r = ref[worst_i];
      std::printf("%s worst %.3g: obs %.17g %.17g %.17g hd %.17g p %.17g d %.17g\n  ref %.17g %.17g %.17g\n  got %.17g %.17g %.17g\n",
        v.name.c_str(), worst_geodetic, w.observer.lat, w.observer.lon, w.observer.h, w.attitude.heading,
        w.attitude.pitch, w.range, r.lat, r.lon, r.h, b.t_lat[worst_i], b.t_lon[worst_i], b.t_h[worst_i]);
    }
    EXPECT_LE(worst_geodetic, kTolerance) << "worst at observer " << w.observer.lat << ", " << w.observer.lon << ", "
                                          << w.observer.h << " heading " << w.attitude.heading << " pitch "
                                          << w.attitude.pitch << " range " << w.range;
    EXPECT_LE(worst_ecef, kTolerance);
    EXPECT_LE(worst_enu, 1e-9);
    char figure[64];
    std::snprintf(figure, sizeof figure, "%.3g m geodetic, %.3g m ECEF", worst_geodetic, worst_ecef);
    RecordProperty(v.name + " max error", figure);
  }
}

// An independent reference in 80-bit long double (64-bit significand: 1e-12 m at the Earth's
// radius): the same closed form, Bowring iterated to convergence. GeographicLib in double is
// itself 5e-9 m from it at worst on this domain, so this shows the kernel's own error.
struct Truth
{
  long double lat = 0;
  long double lon = 0;
  long double h = 0;
};

Truth truth(const Observation& o)
{
  using LD = long double;
  const LD a = 6378137.0L;
  const LD f = 1 / 298.257223563L;
  const LD e2 = f * (2 - f);
  const LD b = a * (1 - f);
  const LD ep2 = e2 / ((1 - f) * (1 - f));
  const LD deg = std::numbers::pi_v<LD> / 180;
  // Degree-exact reduction first, as the kernels and GeographicLib do.
  const auto sincos = [&](double x, LD& s, LD& c) {
    int q = 0;
    const LD r = std::remquo(static_cast<LD>(x), 90.0L, &q) * deg;
    const LD sr = std::sin(r);
    const LD cr = std::cos(r);
    const LD table[4][2] = {{sr, cr}, {cr, -sr}, {-sr, -cr}, {-cr, sr}};
    s = table[static_cast<unsigned>(q) & 3U][0];
    c = table[static_cast<unsigned>(q) & 3U][1];
  };
  LD sl = 0, cl = 0, so = 0, co = 0, sh = 0, ch = 0, sp = 0, cp = 0;
  sincos(o.observer.lat, sl, cl);
  sincos(o.observer.lon, so, co);
  sincos(o.attitude.heading, sh, ch);
  sincos(o.attitude.pitch, sp, cp);
  const LD d = o.range;
  const LD e = d * cp * sh;
  const LD n = d * cp * ch;
  const LD u = d * sp;
  const LD big_n = a / std::sqrt(1 - e2 * sl * sl);
  const LD x = (big_n + o.observer.h) * cl * co - so * e - sl * co * n + cl * co * u;
  const LD y = (big_n + o.observer.h) * cl * so + co * e - sl * so * n + cl * so * u;
  const LD z = (big_n * (1 - e2) + o.observer.h) * sl + cl * n + sl * u;
  const LD p = std::sqrt(x * x + y * y);
  LD beta = std::atan2(z, (1 - f) * p);
  LD phi = 0;
  for (int i = 0; i < 8; ++i)
  {
    const LD cb = std::cos(beta);
    const LD sb = std::sin(beta);
    phi = std::atan2(z + ep2 * b * sb * sb * sb, p - e2 * a * cb * cb * cb);
    beta = std::atan2((1 - f) * std::sin(phi), std::cos(phi));
  }
  const LD hh = (p - a * std::cos(beta)) * std::cos(phi) + (z - b * std::sin(beta)) * std::sin(phi);
  return {phi / deg, std::atan2(y, x) / deg, hh};
}

TEST(BatchKernel, AgreesWithALongDoubleReference)
{
  const std::vector<Observation> obs = domain(100'000, 31);
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch b(obs);
    tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
    double worst = 0;
    for (std::size_t i = 0; i < obs.size(); ++i)
    {
      const Truth t = truth(obs[i]);
      // The distance in long double: the kernel's result is what is measured.
      const long double dlat = static_cast<long double>(b.t_lat[i]) - t.lat;
      const long double dlon = std::remainder(static_cast<long double>(b.t_lon[i]) - t.lon, 360.0L);
      const double lat = static_cast<double>(t.lat);
      const double one_degree = distance(lat, 0, static_cast<double>(t.h), lat + 1e-9, 0, static_cast<double>(t.h)) * 1e9;
      const double east_degree =
        distance(lat, 0, static_cast<double>(t.h), lat, 1e-9, static_cast<double>(t.h)) * 1e9;
      const double north_m = static_cast<double>(dlat) * one_degree;
      const double east_m = static_cast<double>(dlon) * east_degree;
      const double up_m = static_cast<double>(static_cast<long double>(b.t_h[i]) - t.h);
      worst = std::max(worst, std::sqrt(north_m * north_m + east_m * east_m + up_m * up_m));
    }
    EXPECT_LE(worst, 5e-9);
    char figure[32];
    std::snprintf(figure, sizeof figure, "%.3g m", worst);
    RecordProperty(v.name + " max error vs long double", figure);
  }
}

TEST(BatchKernel, EcefToGeodeticAgreesWithGeocentricReverse)
{
  // The ECEF -> geodetic step alone over a wider band of heights than positioning needs
  // (-10 km .. 1000 km), on the kernel's own ECEF output: lat, lon, h against
  // Geocentric::Reverse of the same point.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Observation> obs;
  for (int i = 0; i < 100'000; ++i)
  {
    const double lat = i % 10 == 0 ? (i % 20 == 0 ? 90 : -90) + (u(rng) - 0.5) * 1e-6 : 180 * u(rng) - 90;
    obs.push_back({0, {std::clamp(lat, -90.0, 90.0), 360 * u(rng) - 180, -10'000 + 1'010'000 * u(rng)},
      {360 * u(rng), 180 * u(rng) - 90, 0}, 10000 * u(rng)});
  }
  const GeographicLib::Geocentric& wgs84 = GeographicLib::Geocentric::WGS84();
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch b(obs);
    tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
    double worst = 0;
    for (std::size_t i = 0; i < obs.size(); ++i)
    {
      double lat = 0;
      double lon = 0;
      double h = 0;
      wgs84.Reverse(b.x[i], b.y[i], b.z[i], lat, lon, h);
      worst = std::max(worst, distance(lat, lon, h, b.t_lat[i], b.t_lon[i], b.t_h[i]));
    }
    EXPECT_LE(worst, kTolerance);
  }
}

TEST(BatchKernel, SimdAndScalarAgree)
{
  const std::vector<Observation> obs = domain(50'000, 77);
  Batch scalar(obs);
  tnav::locate(scalar.in(), scalar.out(), {.kernel = BatchKernel::scalar});
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch b(obs);
    tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
    for (std::size_t i = 0; i < obs.size(); ++i)
    {
      ASSERT_LE(distance(scalar.t_lat[i], scalar.t_lon[i], scalar.t_h[i], b.t_lat[i], b.t_lon[i], b.t_h[i]), kTolerance)
        << i;
      const double ecef[3] = {scalar.x[i], scalar.y[i], scalar.z[i]};
      ASSERT_LE(ecef_error(b, i, ecef), kTolerance) << i;
    }
  }
}

TEST(BatchKernel, HandWorkedCases)
{
  // Straight up from the north pole; due east on the equator (docs/method.md section 2): ECEF (a, 1000, 0).
  constexpr double a = 6378137.0;
  const std::vector<Observation> obs{{0, {90, 0, 12}, {123, 90, 0}, 100}, {0, {0, 0, 0}, {90, 0, 0}, 1000},
    {0, {-90, 45, 0}, {0, -90, 0}, 50}};
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch b(obs);
    tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
    EXPECT_NEAR(b.t_lat[0], 90, 1e-12);
    EXPECT_NEAR(b.t_h[0], 112, 1e-8);
    EXPECT_EQ(b.e[0], 0.0); // degree-exact: pitch 90 has no horizontal part
    EXPECT_EQ(b.n[0], 0.0);
    EXPECT_NEAR(b.x[1], a, 1e-9);
    EXPECT_NEAR(b.y[1], 1000, 1e-9);
    EXPECT_EQ(b.z[1], 0.0);
    EXPECT_EQ(b.t_lat[1], 0.0);
    EXPECT_NEAR(b.t_lon[1], std::atan2(1000.0, a) / kDegree, 1e-13);
    EXPECT_NEAR(b.t_h[1], std::hypot(a, 1000.0) - a, 1e-8);
    EXPECT_NEAR(b.t_lat[2], -90, 1e-12);
    EXPECT_NEAR(b.t_h[2], -50, 1e-8);
  }
}

TEST(BatchKernel, LargeAnglesAreReducedExactly)
{
  // Headings and longitudes of any finite size: 1e17 + 90 degrees is not a multiple of 90 once
  // rounded to a double, so the reference is GeographicLib's exact remquo-based sincosd.
  const std::vector<Observation> obs{{0, {45, 1e16 + 126, 100}, {1e17 + 90, 2, 0}, 1000},
    {0, {-30, -7.2e15, 0}, {-3.6e20, 10, 0}, 500}, {0, {10, 20, 30}, {1e15 + 0.5, -5, 0}, 2000},
    {0, {10, 20, 30}, {123456789012.25, -5, 0}, 2000}};
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch b(obs);
    tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
    for (std::size_t i = 0; i < obs.size(); ++i)
    {
      const Reference r = reference(obs[i]);
      EXPECT_LE(distance(r.lat, r.lon, r.h, b.t_lat[i], b.t_lon[i], b.t_h[i]), kTolerance) << i;
    }
  }
}

TEST(BatchKernel, NanInNanOut)
{
  // Each input field in turn is NaN or infinite, at a lane in the middle of a vector and in the
  // partial vector at the end; the neighbours stay finite and exact.
  const Observation good{0, {45, 126, 200}, {30, 2, 0}, 1000};
  const Reference r = reference(good);
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    for (int field = 0; field < 6; ++field)
    {
      for (const double bad : {kNaN, HUGE_VAL, -HUGE_VAL})
      {
        for (const std::size_t at : {std::size_t{5}, std::size_t{18}})
        {
          std::vector<Observation> obs(19, good);
          double* const fields[6] = {&obs[at].observer.lat, &obs[at].observer.lon, &obs[at].observer.h,
            &obs[at].attitude.heading, &obs[at].attitude.pitch, &obs[at].range};
          *fields[field] = bad;
          Batch b(obs);
          tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
          for (const auto* col : {&b.t_lat, &b.t_lon, &b.t_h, &b.x, &b.y, &b.z, &b.e, &b.n, &b.u})
          {
            EXPECT_TRUE(std::isnan((*col)[at])) << "field " << field << " = " << bad << " at " << at;
          }
          for (std::size_t i = 0; i < obs.size(); ++i)
          {
            if (i != at)
            {
              ASSERT_LE(distance(r.lat, r.lon, r.h, b.t_lat[i], b.t_lon[i], b.t_h[i]), kTolerance) << i;
            }
          }
        }
      }
    }
  }
}

TEST(BatchKernel, ResultsDoNotDependOnTheThreadSplit)
{
  const std::vector<Observation> obs = domain(10'007, 3); // not a multiple of any vector or chunk
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch one(obs);
    tnav::locate(one.in(), one.out(), {.threads = 1, .kernel = v.kernel});
    for (const unsigned threads : {2U, 3U, 0U})
    {
      Batch many(obs);
      tnav::locate(many.in(), many.out(), {.threads = threads, .min_chunk = 999, .kernel = v.kernel});
      // Bit for bit: every observation is computed on its own, whatever chunk it falls in.
      EXPECT_EQ(many.t_lat, one.t_lat) << threads;
      EXPECT_EQ(many.t_lon, one.t_lon);
      EXPECT_EQ(many.t_h, one.t_h);
      EXPECT_EQ(many.x, one.x);
      EXPECT_EQ(many.e, one.e);
    }
  }
}

TEST(BatchKernel, StructurePathEqualsColumnPath)
{
  const std::vector<Observation> obs = domain(3'001, 9);
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    Batch b(obs);
    tnav::locate(b.in(), b.out(), {.kernel = v.kernel});
    std::vector<tnav::TargetFix> fixes(obs.size());
    tnav::locate(obs, fixes, {.threads = 2, .min_chunk = 1000, .kernel = v.kernel});
    for (std::size_t i = 0; i < obs.size(); ++i)
    {
      ASSERT_EQ(fixes[i].geodetic, (tnav::Geodetic{b.t_lat[i], b.t_lon[i], b.t_h[i]})) << i;
      ASSERT_EQ(fixes[i].ecef, tnav::Vector3(b.x[i], b.y[i], b.z[i])) << i;
      ASSERT_EQ(fixes[i].enu, tnav::Vector3(b.e[i], b.n[i], b.u[i])) << i;
    }
  }
}

TEST(BatchKernel, RefusesColumnsOfOtherSizes)
{
  const std::vector<Observation> obs = domain(10, 1);
  Batch b(obs);
  b.pitch.pop_back();
  EXPECT_THROW(tnav::locate(b.in(), b.out()), std::invalid_argument);
  Batch c(obs);
  c.u.pop_back();
  EXPECT_THROW(tnav::locate(c.in(), c.out()), std::invalid_argument);
  Batch d(obs);
  d.nu.pop_back();
  EXPECT_THROW(tnav::target_covariance(d.in(), tnav::SensorModel::paper(), d.cov()), std::invalid_argument);
}

tnav::SensorModel busy_model()
{
  // Every parameter of the model non-zero, systematic and random parts different.
  tnav::SensorModel m;
  m.east = {0.2, 0.05};
  m.north = {0.15, 0.07};
  m.up = {0.3, 0.1};
  m.heading = {0.2, 0.03};
  m.pitch = {0.1, 0.02};
  m.range.constant = {0.01, 0.003};
  m.range.proportional = {0.0015, 0.0002};
  return m;
}

TEST(BatchKernel, CovarianceEqualsTargetCovariance)
{
  const std::vector<Observation> obs = domain(20'000, 12);
  for (const tnav::SensorModel& model : {tnav::SensorModel::paper(), busy_model()})
  {
    for (const Variant& v : variants())
    {
      SCOPED_TRACE(v.name);
      const ForceTarget force(v);
      Batch b(obs);
      tnav::locate(b.in(), b.out(), model, b.cov(), {.kernel = v.kernel});
      Batch only(obs);
      tnav::target_covariance(only.in(), model, only.cov(), {.threads = 2, .min_chunk = 1000, .kernel = v.kernel});
      Batch positions(obs);
      tnav::locate(positions.in(), positions.out(), {.kernel = v.kernel});
      EXPECT_EQ(b.t_lat, positions.t_lat); // the covariance does not change the positions
      EXPECT_EQ(b.ee, only.ee);
      EXPECT_EQ(b.nu, only.nu);
      for (std::size_t i = 0; i < obs.size(); ++i)
      {
        const tnav::Covariance3 c = tnav::target_covariance(obs[i], model);
        const double got[6] = {b.ee[i], b.en[i], b.eu[i], b.nn[i], b.nu[i], b.uu[i]};
        const double want[6] = {c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2)};
        // Relative to the matrix's size: off-diagonal terms can be sums that cancel.
        const double scale = c.diagonal().maxCoeff();
        for (int k = 0; k < 6; ++k)
        {
          ASSERT_NEAR(got[k], want[k], 1e-12 * scale) << "entry " << k << " of observation " << i;
        }
      }
    }
  }
}

TEST(BatchKernel, CovarianceNanInNanOut)
{
  const Observation good{0, {45, 126, 200}, {30, 2, 0}, 1000};
  for (const Variant& v : variants())
  {
    SCOPED_TRACE(v.name);
    const ForceTarget force(v);
    for (int field = 0; field < 3; ++field)
    {
      std::vector<Observation> obs(13, good);
      double* const fields[3] = {&obs[3].attitude.heading, &obs[3].attitude.pitch, &obs[3].range};
      *fields[field] = kNaN;
      obs[12].observer.lat = kNaN; // the covariance does not depend on the observer's position
      Batch b(obs);
      tnav::locate(b.in(), b.out(), tnav::SensorModel::paper(), b.cov(), {.kernel = v.kernel});
      for (const auto* col : {&b.ee, &b.en, &b.eu, &b.nn, &b.nu, &b.uu})
      {
        EXPECT_TRUE(std::isnan((*col)[3])) << field;
        EXPECT_FALSE(std::isnan((*col)[2]));
        EXPECT_FALSE(std::isnan((*col)[12]));
      }
      EXPECT_TRUE(std::isnan(b.t_lat[12]));
    }
  }
}

} // namespace
