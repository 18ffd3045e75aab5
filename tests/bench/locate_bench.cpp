// Throughput of the batch positioning path (one thread and every hardware thread) beside
// GeographicLib's LocalCartesian (Reset + Reverse), one observation at a time, on the same
// observations. Prints observations per second and the ratios, from one run.
//
//   build/release/tests/bench/tnav_bench_locate [--n=N] [Google Benchmark flags]

#include <tnav/core/positioning.hpp>

#include <GeographicLib/LocalCartesian.hpp>
#include <GeographicLib/Math.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <thread>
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
BENCHMARK(BM_Batch1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BatchAll)->Unit(benchmark::kMillisecond)->UseRealTime();

// Keeps each benchmark's items_per_second to print the ratios after the table.
class RatioReporter : public benchmark::ConsoleReporter
{
public:
  void ReportRuns(const std::vector<Run>& runs) override
  {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs)
    {
      const auto it = run.counters.find("items_per_second");
      if (it != run.counters.end() && run.run_type == Run::RT_Iteration)
      {
        rate[run.benchmark_name()] = it->second.value;
      }
    }
  }
  std::map<std::string, double> rate;
};

} // namespace

int main(int argc, char** argv)
{
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i)
  {
    if (std::strncmp(argv[i], "--n=", 4) == 0)
    {
      g_n = std::stoul(argv[i] + 4);
    }
    else
    {
      args.push_back(argv[i]);
    }
  }
  int n_args = static_cast<int>(args.size());
  benchmark::Initialize(&n_args, args.data());
  std::printf("method: %zu random observations (lat, lon, h in -100..10000 m, heading, pitch +-90, range 1..5000 m), "
              "each benchmark computes all of them per iteration; wall-clock time; %u hardware threads\n",
    g_n, std::thread::hardware_concurrency());
  (void)observations();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double glib = reporter.rate["BM_GeographicLibLocalCartesian/real_time"];
  const double one = reporter.rate["BM_Batch1/real_time"];
  const double all = reporter.rate["BM_BatchAll/real_time"];
  if (glib > 0 && one > 0 && all > 0)
  {
    std::printf("\nobservations per second: GeographicLib LocalCartesian %.3g, tnav batch 1 thread %.3g, "
                "all threads %.3g\n",
      glib, one, all);
    std::printf("ratio to GeographicLib: batch 1 thread %.2fx, all threads %.2fx; thread scaling %.2fx\n",
      one / glib, all / glib, all / one);
  }
  benchmark::Shutdown();
  return 0;
}
