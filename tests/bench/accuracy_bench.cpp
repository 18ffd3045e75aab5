// The uncertainty figures of one covariance: tnav::accuracy (the 1-sigma ellipsoid, CEP50, CE90,
// LE90, SEP50, SEP90) and tnav::radius_holding alone, on the covariances of the paper's sensor
// model for targets at 10 m .. 5 km in every direction (axis ratios from about 1 : 1 to 1 : 1e-3),
// and on nearly degenerate ones (1 : 1e-6).
//
//   build/release/tests/bench/tnav_bench_accuracy

#include <tnav/core/uncertainty.hpp>

#include <benchmark/benchmark.h>

#include <array>
#include <random>
#include <vector>

namespace
{

std::vector<tnav::Covariance3> paper_covariances()
{
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> heading(0, 360);
  std::uniform_real_distribution<double> pitch(-30, 30);
  std::uniform_real_distribution<double> range(10, 5000);
  const tnav::SensorModel model = tnav::SensorModel::paper();
  std::vector<tnav::Covariance3> out;
  for (int i = 0; i < 1024; ++i)
  {
    const tnav::Observation o{0, {45, 126, 200}, {heading(rng), pitch(rng), 0}, range(rng)};
    out.push_back(tnav::target_covariance(o, model));
  }
  return out;
}

void BM_Accuracy(benchmark::State& state)
{
  const auto covariances = paper_covariances();
  std::size_t i = 0;
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(tnav::accuracy(covariances[i++ % covariances.size()]));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_AccuracyNearlyDegenerate(benchmark::State& state)
{
  std::vector<tnav::Covariance3> covariances;
  for (const double r : {1e-6, 1e-4, 1e-2})
  {
    covariances.push_back(tnav::Vector3(1, r, r).asDiagonal());
    covariances.push_back(tnav::Vector3(1, 1, r).asDiagonal());
    covariances.push_back(tnav::Vector3(r, 1, 0).asDiagonal());
  }
  std::size_t i = 0;
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(tnav::accuracy(covariances[i++ % covariances.size()]));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_RadiusHolding3D(benchmark::State& state)
{
  const auto covariances = paper_covariances();
  std::vector<std::array<double, 3>> diagonals;
  for (const auto& c : covariances)
  {
    diagonals.push_back({c(0, 0), c(1, 1), c(2, 2)});
  }
  const double p = static_cast<double>(state.range(0)) / 100;
  std::size_t i = 0;
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(tnav::radius_holding(diagonals[i++ % diagonals.size()], p));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_RadiusHolding2D(benchmark::State& state)
{
  const auto covariances = paper_covariances();
  std::vector<std::array<double, 2>> diagonals;
  for (const auto& c : covariances)
  {
    diagonals.push_back({c(0, 0), c(1, 1)});
  }
  const double p = static_cast<double>(state.range(0)) / 100;
  std::size_t i = 0;
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(tnav::radius_holding(diagonals[i++ % diagonals.size()], p));
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

BENCHMARK(BM_Accuracy)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AccuracyNearlyDegenerate)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RadiusHolding3D)->Arg(50)->Arg(90)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RadiusHolding2D)->Arg(50)->Arg(90)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
