#include <tnav/core/positioning.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/parse.hpp>

#include <GeographicLib/Math.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

namespace tnav
{

Vector3 line_of_sight_enu(const Attitude& attitude, double range)
{
  double sin_h = 0;
  double cos_h = 0;
  double sin_p = 0;
  double cos_p = 0;
  // Degree-exact: heading 90 gives exactly east, pitch 90 exactly up.
  GeographicLib::Math::sincosd(attitude.heading, sin_h, cos_h);
  GeographicLib::Math::sincosd(attitude.pitch, sin_p, cos_p);
  return range * Vector3(cos_p * sin_h, cos_p * cos_h, sin_p);
}

void validate(const Observation& observation)
{
  check_range(observation.observer.lat, -90, 90, true, "lat", "degrees in [-90, 90]");
  check_range(observation.observer.lon, -180, 360, false, "lon", "degrees in [-180, 360)");
  check_finite(observation.observer.h, "h", "a finite height in metres");
  check_finite(observation.attitude.heading, "heading", "finite degrees");
  check_range(observation.attitude.pitch, -90, 90, true, "pitch", "degrees in [-90, 90]");
  check_finite(observation.attitude.roll, "roll", "finite degrees");
  check_positive(observation.range, "range", "a finite distance in metres > 0");
}

TargetFix locate(const Observation& observation)
{
  const LocalFrame frame(observation.observer);
  TargetFix fix;
  fix.enu = line_of_sight_enu(observation.attitude, observation.range);
  fix.ecef = frame.ecef_from_enu(fix.enu);
  fix.geodetic = to_geodetic(fix.ecef);
  return fix;
}

void locate(std::span<const Observation> in, std::span<TargetFix> out, BatchOptions options)
{
  if (in.size() != out.size())
  {
    throw std::invalid_argument("tnav::locate: input and output spans differ in size");
  }
  const auto run = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
    {
      out[i] = locate(in[i]);
    }
  };

  const std::size_t n = in.size();
  std::size_t threads = options.threads != 0 ? options.threads : std::thread::hardware_concurrency();
  threads = std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(1, n / std::max<std::size_t>(1, options.min_chunk)));
  if (threads == 1)
  {
    run(0, n);
    return;
  }
  std::vector<std::jthread> workers;
  workers.reserve(threads - 1);
  const std::size_t chunk = (n + threads - 1) / threads;
  for (std::size_t t = 1; t < threads; ++t)
  {
    workers.emplace_back(run, std::min(n, t * chunk), std::min(n, (t + 1) * chunk));
  }
  run(0, std::min(n, chunk));
  // jthread joins on destruction.
}

} // namespace tnav
