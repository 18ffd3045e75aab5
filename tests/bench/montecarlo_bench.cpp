// Monte Carlo draws per second through the batch positioning path (tnav::monte_carlo_covariance:
// draw the perturbed observations, locate them in one batch, accumulate the ENU covariance), on
// one thread and on every hardware thread.
//
//   build/release/tests/bench/tnav_bench_montecarlo

#include <tnav/core/uncertainty.hpp>
#include <tnav/simulation/simulation.hpp>

#include <benchmark/benchmark.h>

#include <array>

namespace
{

void monte_carlo(benchmark::State& state, unsigned threads)
{
  const tnav::Observation truth{0, {45, 126, 200}, {30, 2, 0}, 1000};
  const tnav::ErrorVector v = tnav::systematic_variances(tnav::SensorModel::paper());
  const std::array<double, 7> variances{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  const auto draws = static_cast<std::size_t>(state.range(0));
  std::uint64_t seed = 1;
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(tnav::monte_carlo_covariance(truth, variances, draws, seed++, threads));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

void BM_MonteCarlo1(benchmark::State& state)
{
  monte_carlo(state, 1);
}

void BM_MonteCarloAll(benchmark::State& state)
{
  monte_carlo(state, 0);
}

BENCHMARK(BM_MonteCarlo1)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MonteCarloAll)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace

BENCHMARK_MAIN();
