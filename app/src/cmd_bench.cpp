// tnav bench: throughput of the batch kernel beside the scalar fallback, GeographicLib and (where
// Debian's python3-pymap3d is installed) pymap3d, on the same random observations in one run.

#include "cli.hpp"

#include <tnav/ops/output.hpp>

#include <tnav/core/batch.hpp>
#include <tnav/core/error.hpp>
#include <tnav/simulation/kernel_bench.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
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

using bench::best_rate;
using bench::Columns;
using bench::kRuns;
using bench::max_distance;
using bench::Pymap3d;
using bench::run_pymap3d;

constexpr std::size_t kMaxObservations = 50'000'000; // 21 columns of doubles: 8.4 GB at most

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
  const double geographiclib = best_rate(n, [&] { bench::locate_geographiclib(c, reference); });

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
