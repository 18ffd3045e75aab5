#include <tnav/simulation/kernel_bench.hpp>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/Math.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <unistd.h>

namespace tnav::bench
{
namespace
{

// Distance (metres) between two nearby geodetic points: north and east through the meridian and
// prime-vertical radii, and the height difference.
double distance(double lat, double lon, double h, double lat2, double lon2, double h2)
{
  const double a = GeographicLib::Constants::WGS84_a();
  const double f = GeographicLib::Constants::WGS84_f();
  const double e2 = f * (2 - f);
  double s = 0;
  double c = 0;
  GeographicLib::Math::sincosd(lat, s, c);
  const double w2 = 1 - e2 * s * s;
  const double n = a / std::sqrt(w2);
  const double m = n * (1 - e2) / w2;
  constexpr double kDegree = std::numbers::pi / 180;
  const double north = (lat2 - lat) * kDegree * (m + h);
  const double east = std::remainder(lon2 - lon, 360.0) * kDegree * (n + h) * c;
  return std::hypot(north, east, h2 - h);
}

// pymap3d's aer2geodetic on numpy arrays of the same observations, by Debian's /usr/bin/python3
// (the one python3-pymap3d installs into), through files in a temporary directory.
constexpr const char* kPymap3dScript = R"(import sys, time
try:
    import numpy as np
    import pymap3d
except ImportError as e:
    print("unavailable", e)
    sys.exit(0)
n = int(sys.argv[2])
lat0, lon0, h0, az, el, srange = np.fromfile(sys.argv[1], dtype="<f8").reshape(6, n)
best = float("inf")
for _ in range(int(sys.argv[4])):
    t = time.perf_counter()
    lat, lon, h = pymap3d.aer2geodetic(az, el, srange, lat0, lon0, h0)
    best = min(best, time.perf_counter() - t)
np.concatenate([np.asarray(lat), np.asarray(lon), np.asarray(h)]).astype("<f8").tofile(sys.argv[3])
print("ok", pymap3d.__version__, n / best)
)";

// Removes the directory when done.
struct TempDir
{
  std::filesystem::path path;
  ~TempDir()
  {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

} // namespace

void locate_geographiclib(const Columns& c, std::vector<Geodetic>& reference)
{
  const std::size_t n = c.lat.size();
  GeographicLib::LocalCartesian lc;
  for (std::size_t i = 0; i < n; ++i)
  {
    double sh = 0;
    double ch = 0;
    double sp = 0;
    double cp = 0;
    GeographicLib::Math::sincosd(c.heading[i], sh, ch);
    GeographicLib::Math::sincosd(c.pitch[i], sp, cp);
    lc.Reset(c.lat[i], c.lon[i], c.h[i]);
    const double d = c.range[i];
    lc.Reverse(d * cp * sh, d * cp * ch, d * sp, reference[i].lat, reference[i].lon, reference[i].h);
  }
}

double max_distance(const std::vector<Geodetic>& ref, const std::vector<double>& lat, const std::vector<double>& lon,
  const std::vector<double>& h)
{
  double worst = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
  {
    const double d = distance(ref[i].lat, ref[i].lon, ref[i].h, lat[i], lon[i], h[i]);
    worst = std::isnan(d) ? HUGE_VAL : std::max(worst, d);
  }
  return worst;
}

std::optional<Pymap3d> run_pymap3d(const Columns& c, const std::vector<Geodetic>& reference, std::string& why_not)
{
  const std::filesystem::path python = "/usr/bin/python3";
  if (!std::filesystem::exists(python))
  {
    why_not = "no /usr/bin/python3";
    return std::nullopt;
  }
  std::string pattern = (std::filesystem::temp_directory_path() / "tnav-bench-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr)
  {
    why_not = "cannot create a temporary directory";
    return std::nullopt;
  }
  const TempDir dir{pattern};
  const std::size_t n = c.lat.size();
  {
    std::ofstream script(dir.path / "bench.py");
    script << kPymap3dScript;
    std::ofstream in(dir.path / "in.bin", std::ios::binary);
    for (const auto* col : {&c.lat, &c.lon, &c.h, &c.heading, &c.pitch, &c.range})
    {
      in.write(reinterpret_cast<const char*>(col->data()), static_cast<std::streamsize>(n * sizeof(double)));
    }
    if (!script || !in)
    {
      why_not = "cannot write the inputs for pymap3d";
      return std::nullopt;
    }
  }
  const std::string command = fmt::format("'{}' '{}' '{}' {} '{}' {} 2>&1", python.string(),
    (dir.path / "bench.py").string(), (dir.path / "in.bin").string(), n, (dir.path / "out.bin").string(), kRuns);
  const std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe)
  {
    why_not = "cannot run /usr/bin/python3";
    return std::nullopt;
  }
  std::string output;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe.get()) != nullptr)
  {
    output += buffer;
  }
  // The script's last line is "ok VERSION RATE" or "unavailable WHY"; warnings may come before.
  std::string last = output.substr(0, output.find_last_not_of('\n') + 1);
  last = last.substr(last.find_last_of('\n') + 1);
  char version[64] = {};
  double rate = 0;
  if (std::sscanf(last.c_str(), "ok %63s %lf", version, &rate) != 2)
  {
    why_not = last.empty() ? "pymap3d did not run" : last;
    return std::nullopt;
  }
  std::vector<double> result(3 * n);
  std::ifstream out(dir.path / "out.bin", std::ios::binary);
  out.read(reinterpret_cast<char*>(result.data()), static_cast<std::streamsize>(result.size() * sizeof(double)));
  if (!out)
  {
    why_not = "pymap3d wrote no result";
    return std::nullopt;
  }
  const std::vector<double> lat(result.begin(), result.begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<double> lon(result.begin() + static_cast<std::ptrdiff_t>(n), result.begin() + static_cast<std::ptrdiff_t>(2 * n));
  const std::vector<double> h(result.begin() + static_cast<std::ptrdiff_t>(2 * n), result.end());
  return Pymap3d{version, rate, max_distance(reference, lat, lon, h)};
}

} // namespace tnav::bench
