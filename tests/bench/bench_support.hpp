#pragma once
/// @file
/// What the benchmarks with a ratio table share: the `--n=N` option (how many observations) and a
/// reporter that keeps each benchmark's items_per_second for the ratios printed after the table.

#include <benchmark/benchmark.h>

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

/// The console table, and each benchmark's items_per_second by name.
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

} // namespace tnav::bench
