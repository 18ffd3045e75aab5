#pragma once
// Private interface between the batch API (batch.cpp), the SIMD kernel (batch_simd.cpp, compiled
// once per instruction set by Highway) and the scalar fallback (batch_scalar.cpp). Raw pointers,
// already offset to the first observation of a chunk: the kernels only see contiguous arrays.

#include <cstddef>

namespace tnav::detail
{

// WGS84 (GeographicLib::Constants::WGS84_a(), WGS84_f()); kept here as constants so that the
// kernels fold them at compile time. tests/core/batch_test.cpp checks them against GeographicLib.
inline constexpr double kWgs84A = 6378137.0;
inline constexpr double kWgs84F = 1 / 298.257223563;
inline constexpr double kWgs84B = kWgs84A * (1 - kWgs84F);
inline constexpr double kWgs84E2 = kWgs84F * (2 - kWgs84F); // first eccentricity squared
// Bowring's constants: e^2 a, and e'^2 b = e^2 a / (1 - f) with e'^2 = e^2 / (1 - f)^2.
inline constexpr double kE2A = kWgs84E2 * kWgs84A;
inline constexpr double kEp2B = kWgs84E2 * kWgs84A / (1 - kWgs84F);

// Angles beyond this size (degrees) are first reduced with std::remainder(x, 360), which is exact:
// below it, x - 90 round(x / 90) is exact in double arithmetic (90 round(x / 90) is an integer
// below 2^52, so the difference is a multiple of ulp(x) no larger than |x|).
inline constexpr double kExactReductionLimit = 1e15;

struct KernelIn
{
  const double* lat = nullptr;
  const double* lon = nullptr;
  const double* h = nullptr;
  const double* heading = nullptr;
  const double* pitch = nullptr;
  const double* range = nullptr;
};

struct KernelOut
{
  double* lat = nullptr;
  double* lon = nullptr;
  double* h = nullptr;
  double* ecef_x = nullptr;
  double* ecef_y = nullptr;
  double* ecef_z = nullptr;
  double* east = nullptr;
  double* north = nullptr;
  double* up = nullptr;
};

struct KernelCov
{
  double* ee = nullptr;
  double* en = nullptr;
  double* eu = nullptr;
  double* nn = nullptr;
  double* nu = nullptr;
  double* uu = nullptr;
};

// Variances of the error parameters of uncertainty.hpp (systematic + random parts; radians for
// the angles): the diagonal of Sigma in J Sigma J^T.
struct CovarianceModel
{
  double east = 0;
  double north = 0;
  double up = 0;
  double heading = 0;
  double pitch = 0;
  double range_constant = 0;
  double range_proportional = 0;
};

// One call computes n observations. `out` null: covariance only (then in.lat, lon, h are unused);
// `cov` null: positions only (`model` unused).
struct KernelJob
{
  KernelIn in;
  const KernelOut* out = nullptr;
  const CovarianceModel* model = nullptr;
  const KernelCov* cov = nullptr;
  std::size_t n = 0;
};

void run_simd_kernel(const KernelJob& job);
void run_scalar_kernel(const KernelJob& job);
const char* simd_target();

} // namespace tnav::detail
