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

} // namespace

std::vector<PairMeasure> measure_all_pairs(
  std::span<const Geodetic> positions, std::span<const EstimateErrors> shots, BatchOptions options)
{
  const std::size_t n = positions.size();
  return measure_pairs(positions, shots, 0, n < 2 ? 0 : n * (n - 1) / 2, options);
}

std::vector<PairMeasure> measure_pairs(std::span<const Geodetic> positions, std::span<const EstimateErrors> shots,
  std::size_t first, std::size_t count, BatchOptions options)
{
  if (positions.size() != shots.size())
  {
    throw std::invalid_argument("tnav::measure_all_pairs: positions and shots differ in size");
  }
  const std::size_t n = positions.size();
  std::vector<LocalFrame> frames;
  frames.reserve(n);
  for (const Geodetic& p : positions)
  {
    frames.emplace_back(p);
  }
  const std::size_t total = n < 2 ? 0 : n * (n - 1) / 2;
  first = std::min(first, total);
  const std::size_t pairs = std::min(count, total - first);
  std::vector<PairMeasure> out(pairs);
  const GeographicLib::Geodesic& geodesic = GeographicLib::Geodesic::WGS84();
  const auto work = [&](std::size_t begin, std::size_t end) {
    if (begin >= end)
    {
      return;
    }
    auto [i, j] = pair_at(first + begin, n);
    for (std::size_t k = begin; k < end; ++k)
    {
      const LocalFrame& a = frames[i];
      const LocalFrame& b = frames[j];
      PairMeasure& m = out[k];
      m.from = i;
      m.to = j;
      // inverse(): slant range and the angles from the ECEF difference in a's frame, the
      // horizontal range on the ellipsoid.
      const Vector3 delta_ecef = b.origin_ecef() - a.origin_ecef();
      m.inverse.slant_range = delta_ecef.norm();
      geodesic.Inverse(positions[i].lat, positions[i].lon, positions[j].lat, positions[j].lon,
        m.inverse.horizontal_range);
      m.inverse.height_difference = positions[j].h - positions[i].h;
      const Vector3 enu = a.rotate_to_enu(delta_ecef);
      const AzimuthElevation ae = azimuth_elevation(enu);
      m.inverse.azimuth = ae.azimuth;
      m.inverse.elevation = ae.elevation;
      // shot.hpp measure_uncertainty(), with each target's errors computed once.
      const Covariance3 cov = difference_covariance(shots[i], shots[j], a);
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
