// tnav bench: throughput of the batch kernel beside the scalar fallback, GeographicLib and (where
// Debian's python3-pymap3d is installed) pymap3d, on the same random observations in one run.

#include "cli.hpp"

#include <tnav/ops/output.hpp>

#include <tnav/core/batch.hpp>
#include <tnav/core/error.hpp>

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/Math.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace tnav::app
{
namespace
{

struct BenchOptions
{
  std::string n = "1000000";
  bool json = false;
};

// Each path runs this many times on all observations; the fastest run counts (the machine may be
// shared: the best run is the one least disturbed).
constexpr int kRuns = 5;
constexpr std::size_t kMaxObservations = 50'000'000; // 21 columns of doubles: 8.4 GB at most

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

struct Pymap3d
{
  std::string version;
  double rate = 0;
  double max_difference = 0; ///< from GeographicLib, metres
};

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

std::size_t count_option(const std::string& value)
{
  const double n = number_option(value, "--n");
  if (!(n >= 1 && n <= static_cast<double>(kMaxObservations) && n == std::floor(n)))
  {
    throw UsageError(fmt::format("--n: '{}' is out of range (expected a whole number of observations in [1, {}])",
      value, kMaxObservations));
  }
  return static_cast<std::size_t>(n);
}

// The 1-minute load average, as the kernel reports it, or "unknown".
std::string load_average()
{
  std::ifstream file("/proc/loadavg");
  std::string first;
  return file >> first ? first : "unknown";
}

void run_bench(const BenchOptions& o)
{
  const std::size_t n = count_option(o.n);
  const std::string load = load_average();
  Columns c(n);
  // Random observations over the whole domain, the same ones every run (fixed seed).
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < n; ++i)
  {
    c.lat[i] = 180 * u(rng) - 90;
    c.lon[i] = 360 * u(rng) - 180;
    c.h[i] = -100 + 10100 * u(rng);
    c.heading[i] = 360 * u(rng);
    c.pitch[i] = 180 * u(rng) - 90;
    c.range[i] = 1 + 4999 * u(rng);
  }

  // GeographicLib one observation at a time: the reference result and the baseline rate.
  std::vector<Geodetic> reference(n);
  const double geographiclib = best_rate(n, [&] {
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
  });

  const SensorModel model = SensorModel::paper();
  const double scalar = best_rate(n, [&] { locate(c.in(), c.out(), {.threads = 1, .kernel = BatchKernel::scalar}); });
  const double scalar_error = max_distance(reference, c.t_lat, c.t_lon, c.t_h);
  const double covariance = best_rate(n, [&] { locate(c.in(), c.out(), model, c.cov(), {.threads = 1}); });
  const double two = best_rate(n, [&] { locate(c.in(), c.out(), {.threads = 2}); });
  const double one = best_rate(n, [&] { locate(c.in(), c.out(), {.threads = 1}); });
  const double simd_error = max_distance(reference, c.t_lat, c.t_lon, c.t_h);
  const double max_error = std::max(simd_error, scalar_error);

  if (o.json)
  {
    ops::print_json({
      {"n", n},
      {"kernel_obs_per_s", {{"1", one}, {"2", two}}},
      {"scalar_obs_per_s", scalar},
      {"geographiclib_obs_per_s", geographiclib},
      {"covariance_obs_per_s", covariance},
      {"max_error_vs_geographiclib_m", max_error},
    });
    return;
  }

  std::string why_not;
  const std::optional<Pymap3d> pymap3d = run_pymap3d(c, reference, why_not);
  const std::string target = simd_target_name();
  std::string text = fmt::format(
    "tnav bench: {} random observations (observer anywhere, h -100..10000 m, heading 0..360, pitch -90..90 deg,\n"
    "range 1..5000 m), each path run {} times on all of them, best run, wall clock, one run of this command;\n"
    "{} hardware threads here, load average {} when it started (above 0.5 the other core was busy and the\n"
    "thread scaling says little).\n"
    "method: structure-of-arrays kernel, SIMD on {} (Highway run-time dispatch): degree-exact Highway Sin,\n"
    "cosines from the sines, observer ECEF in closed form, two Bowring steps for ECEF -> geodetic, atan2\n"
    "composed from Highway Atan; the scalar fallback runs the same steps on libm. GeographicLib: LocalCartesian\n"
    "Reset + Reverse per observation. pymap3d: aer2geodetic on numpy arrays, by /usr/bin/python3.\n\n",
    n, kRuns, std::thread::hardware_concurrency(), load, target);
  const auto row = [&](const std::string& path, double rate) {
    const std::string vs_pymap3d = pymap3d ? fmt::format("{:>8.2f}x", rate / pymap3d->rate) : fmt::format("{:>9}", "-");
    text += fmt::format("  {:<48} {:>9.3g} {:>8.2f}x {}\n", path, rate, rate / geographiclib, vs_pymap3d);
  };
  text += fmt::format("  {:<48} {:>9} {:>9} {:>9}\n", "path", "obs/s", "vs GLib", "vs pymap3d");
  row(fmt::format("tnav kernel ({}), 1 thread", target), one);
  row(fmt::format("tnav kernel ({}), 2 threads", target), two);
  row(fmt::format("tnav kernel ({}) + ENU covariance, 1 thread", target), covariance);
  row("tnav scalar fallback (libm), 1 thread", scalar);
  row("GeographicLib LocalCartesian, 1 thread", geographiclib);
  if (pymap3d)
  {
    row(fmt::format("pymap3d {} aer2geodetic (numpy), 1 thread", pymap3d->version), pymap3d->rate);
  }
  text += fmt::format("\nthread scaling 1 -> 2: {:.2f}x\n", two / one);
  text += fmt::format("max difference from GeographicLib: kernel {:.3g} m, scalar fallback {:.3g} m", simd_error, scalar_error);
  text += pymap3d ? fmt::format(", pymap3d {:.3g} m\n", pymap3d->max_difference) : "\n";
  if (!pymap3d)
  {
    text += fmt::format("pymap3d: not measured ({})\n", why_not);
  }
  std::fputs(text.c_str(), stdout);
}

} // namespace

void add_bench(CLI::App& app)
{
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench",
    "Measure the batch positioning kernel against its scalar fallback, GeographicLib and pymap3d on N random "
    "observations");
  cmd->add_option("--n", opts->n, "Number of random observations (default 1000000)")->type_name("N");
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: n, kernel_obs_per_s {\"1\", \"2\"}, scalar_obs_per_s, geographiclib_obs_per_s, "
    "covariance_obs_per_s, max_error_vs_geographiclib_m (pymap3d is not run)");
  cmd->callback([opts] { run_bench(*opts); });
}

} // namespace tnav::app
