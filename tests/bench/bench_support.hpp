#pragma once
/// @file
/// What the benchmarks with a ratio table share: the `--n=N` option (how many observations) and a
/// reporter that keeps each benchmark's items_per_second for the ratios printed after the table.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace tnav::bench
{

/// Takes `--n=N` out of the arguments into `n`; returns the rest for benchmark::Initialize.
inline std::vector<char*> take_n_option(int argc, char** argv, std::size_t& n)
{
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i)
  {
    if (std::strncmp(argv[i], "--n=", 4) == 0)
    {
      n = std::stoul(argv[i] + 4);
    }
    else
    {
      args.push_back(argv[i]);
    }
  }
  return args;
}

/// The console table, and each benchmark's items_per_second by name: the median of its
/// repetitions when there are several (`--benchmark_repetitions=5
/// --benchmark_enable_random_interleaving=true` interleaves them, so that a noisy spell of a shared
/// machine falls on every benchmark alike).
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
        std::vector<double>& all = runs_[run.benchmark_name()];
        all.push_back(it->second.value);
        std::vector<double> sorted = all;
        std::sort(sorted.begin(), sorted.end());
        const std::size_t m = sorted.size() / 2;
        rate[run.benchmark_name()] = sorted.size() % 2 == 1 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
      }
    }
  }
  /// Repetitions seen of each benchmark.
  [[nodiscard]] std::size_t repetitions(const std::string& name) const
  {
    const auto it = runs_.find(name);
    return it == runs_.end() ? 0 : it->second.size();
  }
  std::map<std::string, double> rate;

private:
  std::map<std::string, std::vector<double>> runs_;
};

} // namespace tnav::bench
