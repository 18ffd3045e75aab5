#include <tnav/core/pairs.hpp>

#include <tnav/core/geodesy.hpp>

#include <GeographicLib/Geodesic.hpp>

#include <algorithm>
#include <stdexcept>
#include <thread>

namespace tnav
{
namespace
{

// The pair (i, j) with i < j at linear index k of the order (0,1), (0,2), ..., (1,2), ...
std::pair<std::size_t, std::size_t> pair_at(std::size_t k, std::size_t n)
{
  std::size_t i = 0;
  std::size_t row = n - 1; // pairs in row i
  while (k >= row)
  {
    k -= row;
    ++i;
    --row;
  }
  return {i, i + 1 + k};
}

struct Target
{
  LocalFrame frame;
  TargetJacobian jacobian;
  Covariance3 own;          // J O J^T: its random errors
  Covariance3 own_attitude; // the same without the observer position's part (for pairs from one fix)
};

} // namespace

std::vector<PairMeasure> measure_all_pairs(std::span<const Geodetic> positions,
  std::span<const Observation> observations, const SensorModel& model, BatchOptions options)
{
  if (positions.size() != observations.size())
  {
    throw std::invalid_argument("tnav::measure_all_pairs: positions and observations differ in size");
  }
  const std::size_t n = positions.size();
  const ErrorVector systematic = systematic_variances(model);
  const ErrorVector random = random_variances(model);
  ErrorVector random_attitude = random;
  random_attitude.head<3>().setZero();
  ErrorVector shared_same_fix = systematic;
  shared_same_fix.head<3>() += random.head<3>();
  std::vector<Target> targets;
  targets.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const TargetJacobian j = target_jacobian(observations[i]);
    targets.push_back({LocalFrame(positions[i]), j, j * random.asDiagonal() * j.transpose(),
      j * random_attitude.asDiagonal() * j.transpose()});
  }
  const std::size_t pairs = n < 2 ? 0 : n * (n - 1) / 2;
  std::vector<PairMeasure> out(pairs);
  const GeographicLib::Geodesic& geodesic = GeographicLib::Geodesic::WGS84();
  const auto work = [&](std::size_t begin, std::size_t end) {
    if (begin >= end)
    {
      return;
    }
    auto [i, j] = pair_at(begin, n);
    for (std::size_t k = begin; k < end; ++k)
    {
      const Target& a = targets[i];
      const Target& b = targets[j];
      PairMeasure& m = out[k];
      m.from = i;
      m.to = j;
      // inverse(): slant range and the angles from the ECEF difference in a's frame, the
      // horizontal range on the ellipsoid.
      const Vector3 delta_ecef = b.frame.origin_ecef() - a.frame.origin_ecef();
      m.inverse.slant_range = delta_ecef.norm();
      geodesic.Inverse(positions[i].lat, positions[i].lon, positions[j].lat, positions[j].lon,
        m.inverse.horizontal_range);
      m.inverse.height_difference = positions[j].h - positions[i].h;
      const Vector3 enu = a.frame.rotate_to_enu(delta_ecef);
      const AzimuthElevation ae = azimuth_elevation(enu);
      m.inverse.azimuth = ae.azimuth;
      m.inverse.elevation = ae.elevation;
      // difference_covariance(), with each target's own part computed once.
      const bool same_fix = observations[i].observer == observations[j].observer;
      const TargetJacobian dj = b.jacobian - a.jacobian;
      const Covariance3 cov = same_fix
                                ? Covariance3(dj * shared_same_fix.asDiagonal() * dj.transpose() + a.own_attitude +
                                              b.own_attitude)
                                : Covariance3(dj * systematic.asDiagonal() * dj.transpose() + a.own + b.own);
      m.sigma = inverse_uncertainty(enu, cov);
      if (++j == n)
      {
        ++i;
        j = i + 1;
      }
    }
  };
  std::size_t threads = options.threads != 0 ? options.threads : std::thread::hardware_concurrency();
  // A pair costs about as much as 50 kernel observations.
  threads = std::clamp<std::size_t>(threads, 1,
    std::max<std::size_t>(1, pairs / std::max<std::size_t>(1, options.min_chunk / 50)));
  const std::size_t chunk = (pairs + threads - 1) / std::max<std::size_t>(1, threads);
  {
    std::vector<std::jthread> workers;
    for (std::size_t t = 1; t < threads; ++t)
    {
      workers.emplace_back(work, std::min(pairs, t * chunk), std::min(pairs, (t + 1) * chunk));
    }
    work(0, std::min(pairs, chunk));
  }
  return out;
}

} // namespace tnav
