// Throughput of the batch positioning paths beside GeographicLib's LocalCartesian (Reset +
// Reverse), one observation at a time, on the same observations: the column kernel of batch.hpp
// (SIMD at one thread and every hardware thread, the scalar fallback, positions + covariance) and
// the array-of-structures locate(span, span). Prints observations per second and the ratios, from
// one run. `tnav bench` gives the same figures (and pymap3d's) to users.
//
//   build/release/tests/bench/tnav_bench_locate [--n=N] [Google Benchmark flags]

#include <tnav/core/batch.hpp>
#include <tnav/core/positioning.hpp>

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/Math.hpp>

#include "bench_support.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace
{

std::size_t g_n = 1'000'000;

const std::vector<tnav::Observation>& observations()
{
  static const std::vector<tnav::Observation> obs = [] {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<tnav::Observation> v(g_n);
    for (auto& o : v)
    {
      o = {0, {180 * u(rng) - 90, 360 * u(rng) - 180, -100 + 10100 * u(rng)}, {360 * u(rng), 180 * u(rng) - 90, 0},
        1 + 4999 * u(rng)};
    }
    return v;
  }();
  return obs;
}

void batch(benchmark::State& state, unsigned threads)
{
  const auto& in = observations();
  std::vector<tnav::TargetFix> out(in.size());
  for (auto _ : state)
  {
    tnav::locate(in, out, {.threads = threads});
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * in.size()));
}

void BM_Batch1(benchmark::State& state)
{
  batch(state, 1);
}

void BM_BatchAll(benchmark::State& state)
{
  batch(state, 0);
}

// The observations as columns, and room for the targets and covariances.
struct Columns
{
  Columns()
  {
    for (const tnav::Observation& o : observations())
    {
      lat.push_back(o.observer.lat);
      lon.push_back(o.observer.lon);
      h.push_back(o.observer.h);
      heading.push_back(o.attitude.heading);
      pitch.push_back(o.attitude.pitch);
      range.push_back(o.range);
    }
    for (auto* c : {&t_lat, &t_lon, &t_h, &x, &y, &z, &e, &n, &u, &ee, &en, &eu, &nn, &nu, &uu})
    {
      c->resize(lat.size());
    }
  }
  [[nodiscard]] tnav::ObservationColumns in() const { return {lat, lon, h, heading, pitch, range}; }
  [[nodiscard]] tnav::TargetColumns out() { return {t_lat, t_lon, t_h, x, y, z, e, n, u}; }
  [[nodiscard]] tnav::CovarianceColumns cov() { return {ee, en, eu, nn, nu, uu}; }

  std::vector<double> lat, lon, h, heading, pitch, range;
  std::vector<double> t_lat, t_lon, t_h, x, y, z, e, n, u;
  std::vector<double> ee, en, eu, nn, nu, uu;
};

void columns(benchmark::State& state, tnav::BatchOptions options, bool with_covariance)
{
  Columns c;
  const tnav::SensorModel model = tnav::SensorModel::paper();
  for (auto _ : state)
  {
    if (with_covariance)
    {
      tnav::locate(c.in(), c.out(), model, c.cov(), options);
    }
    else
    {
      tnav::locate(c.in(), c.out(), options);
    }
    benchmark::DoNotOptimize(c.t_lat.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * c.lat.size()));
  state.SetLabel(options.kernel == tnav::BatchKernel::simd ? tnav::simd_target_name() : "scalar");
}

void BM_Kernel1(benchmark::State& state)
{
  columns(state, {.threads = 1}, false);
}

void BM_KernelAll(benchmark::State& state)
{
  columns(state, {.threads = 0}, false);
}

void BM_KernelScalar(benchmark::State& state)
{
  columns(state, {.threads = 1, .kernel = tnav::BatchKernel::scalar}, false);
}

void BM_KernelCovariance1(benchmark::State& state)
{
  columns(state, {.threads = 1}, true);
}

void BM_GeographicLibLocalCartesian(benchmark::State& state)
{
  const auto& in = observations();
  std::vector<tnav::Geodetic> out(in.size());
  GeographicLib::LocalCartesian lc;
  for (auto _ : state)
  {
    for (std::size_t i = 0; i < in.size(); ++i)
    {
      const tnav::Observation& o = in[i];
      double sh = 0;
      double ch = 0;
      double sp = 0;
      double cp = 0;
      GeographicLib::Math::sincosd(o.attitude.heading, sh, ch);
      GeographicLib::Math::sincosd(o.attitude.pitch, sp, cp);
      lc.Reset(o.observer.lat, o.observer.lon, o.observer.h);
      lc.Reverse(o.range * cp * sh, o.range * cp * ch, o.range * sp, out[i].lat, out[i].lon, out[i].h);
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * in.size()));
}

BENCHMARK(BM_GeographicLibLocalCartesian)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KernelScalar)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Kernel1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KernelAll)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KernelCovariance1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Batch1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BatchAll)->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace

int main(int argc, char** argv)
{
  std::vector<char*> args = tnav::bench::take_n_option(argc, argv, g_n);
  int n_args = static_cast<int>(args.size());
  benchmark::Initialize(&n_args, args.data());
  std::printf("method: %zu random observations (lat, lon, h in -100..10000 m, heading, pitch +-90, range 1..5000 m), "
              "each benchmark computes all of them per iteration; wall-clock time; %u hardware threads\n",
    g_n, std::thread::hardware_concurrency());
  (void)observations();
  tnav::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double glib = reporter.rate["BM_GeographicLibLocalCartesian/real_time"];
  if (glib > 0)
  {
    std::printf("\nobservations per second, and the ratio to GeographicLib LocalCartesian (%.3g):\n", glib);
    const std::pair<const char*, const char*> rows[] = {{"BM_Kernel1/real_time", "kernel (SIMD), 1 thread"},
      {"BM_KernelAll/real_time", "kernel (SIMD), all threads"},
      {"BM_KernelCovariance1/real_time", "kernel (SIMD) + covariance, 1 thread"},
      {"BM_KernelScalar/real_time", "kernel, scalar fallback, 1 thread"},
      {"BM_Batch1/real_time", "locate(span, span), 1 thread"}, {"BM_BatchAll/real_time", "locate(span, span), all threads"}};
    for (const auto& [name, label] : rows)
    {
      const double rate = reporter.rate[name];
      if (rate > 0)
      {
        std::printf("  %-40s %10.3g  %6.2fx\n", label, rate, rate / glib);
      }
    }
    const double one = reporter.rate["BM_Kernel1/real_time"];
    const double all = reporter.rate["BM_KernelAll/real_time"];
    if (one > 0 && all > 0)
    {
      std::printf("thread scaling of the kernel: %.2fx\n", all / one);
    }
  }
  benchmark::Shutdown();
  return 0;
}
