#pragma once
/// @file
/// What `tnav bench` measures the batch kernel (tnav/core/batch.hpp) against, and how it times
/// them: GeographicLib's LocalCartesian one observation at a time (the reference result), pymap3d
/// where Debian's python3-pymap3d is installed, and the distance of a result from the reference.

#include <tnav/core/batch.hpp>
#include <tnav/core/types.hpp>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace tnav::bench
{

/// Each path runs this many times on all observations; the fastest run counts (the machine may be
/// shared: the best run is the one least disturbed).
inline constexpr int kRuns = 5;

using Clock = std::chrono::steady_clock;

template <class Work>
double best_rate(std::size_t n, const Work& work)
{
  double best = 0;
  for (int run = 0; run < kRuns; ++run)
  {
    const auto start = Clock::now();
    work();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    best = std::max(best, static_cast<double>(n) / std::max(seconds, 1e-9));
  }
  return best;
}

struct Columns
{
  explicit Columns(std::size_t n)
  {
    for (auto* c : {&lat, &lon, &h, &heading, &pitch, &range, &t_lat, &t_lon, &t_h, &x, &y, &z, &e, &nn, &u, &c_ee,
           &c_en, &c_eu, &c_nn, &c_nu, &c_uu})
    {
      c->resize(n);
    }
  }
  [[nodiscard]] ObservationColumns in() const { return {lat, lon, h, heading, pitch, range}; }
  [[nodiscard]] TargetColumns out() { return {t_lat, t_lon, t_h, x, y, z, e, nn, u}; }
  [[nodiscard]] CovarianceColumns cov() { return {c_ee, c_en, c_eu, c_nn, c_nu, c_uu}; }

  std::vector<double> lat, lon, h, heading, pitch, range;
  std::vector<double> t_lat, t_lon, t_h, x, y, z, e, nn, u;
  std::vector<double> c_ee, c_en, c_eu, c_nn, c_nu, c_uu;
};

/// GeographicLib one observation at a time (LocalCartesian Reset + Reverse): the reference result
/// of the observations of `c`, into `reference` (of their size), and the baseline rate.
void locate_geographiclib(const Columns& c, std::vector<Geodetic>& reference);

/// The largest distance (metres) of the points `lat`, `lon`, `h` from `ref`, point by point
/// (infinite when one is NaN).
[[nodiscard]] double max_distance(const std::vector<Geodetic>& ref, const std::vector<double>& lat,
  const std::vector<double>& lon, const std::vector<double>& h);

struct Pymap3d
{
  std::string version;
  double rate = 0;
  double max_difference = 0; ///< from GeographicLib, metres
};

/// pymap3d's aer2geodetic on numpy arrays of the observations of `c`, by Debian's /usr/bin/python3
/// (the one python3-pymap3d installs into), through files in a temporary directory, kRuns times;
/// its best rate and its largest distance from `reference`. Nothing, and `why_not` says why, where
/// it cannot run.
[[nodiscard]] std::optional<Pymap3d> run_pymap3d(
  const Columns& c, const std::vector<Geodetic>& reference, std::string& why_not);

} // namespace tnav::bench
