// The cost of one shot stored from the survey shell (tnav survey) in a session that already holds
// 1e2 or N (default 1e6) observations: what the shell does per shot, `Project::import` of one
// sighting (its own transaction, with the session's sensor model and the sigmas a device stream
// reported), then `last_observation_id` and `target(id)` to read the stored target back. Beside
// it, a reference sighting stored the same way (its name is checked against the session's target
// names) and the shell's `status` (`Project::sessions()`). The session is prefilled by one bulk
// import before the clock starts; every timed shot is new (no duplicate), so the session grows by
// the shots taken. Prints the cost at N against the cost at 1e2, from one run:
//
//   build/release/tests/bench/tnav_bench_survey [--n=N] [Google Benchmark flags]

#include <tnav/storage/project.hpp>

#include "bench_support.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace
{

namespace fs = std::filesystem;
using tnav::storage::ImportOptions;
using tnav::storage::Project;

std::size_t g_n = 1'000'000;
constexpr std::size_t kSmall = 100;
const std::string kSession = "survey";

fs::path bench_dir()
{
  return fs::temp_directory_path() / ("tnav_bench_survey_" + std::to_string(::getpid()));
}

tnav::Observation observation(double time, std::mt19937_64& rng)
{
  std::uniform_real_distribution<double> u(0, 1);
  return {time, {45 + 0.01 * u(rng), 126 + 0.01 * u(rng), 200}, {360 * u(rng), 10 * u(rng) - 5, 0},
    50 + 1950 * u(rng)};
}

// A project whose session holds `n` target observations and one reference point, made once per
// size by one bulk import (without the figures: they do not change what a later shot costs).
struct Survey
{
  Project project;
  double next_time = 0;
  std::size_t shots = 0;
  std::mt19937_64 rng{7};
};

std::map<std::size_t, std::unique_ptr<Survey>> g_surveys;

Survey& survey(std::size_t n)
{
  auto it = g_surveys.find(n);
  if (it == g_surveys.end())
  {
    fs::create_directories(bench_dir());
    const fs::path file = bench_dir() / ("survey_" + std::to_string(n) + ".gpkg");
    fs::remove(file);
    std::mt19937_64 rng(2026);
    std::vector<tnav::Sighting> rows(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      rows[i].name = "T" + std::to_string(i);
      rows[i].line = i + 2;
      rows[i].observation = observation(1.8e9 + 0.5 * static_cast<double>(i), rng);
    }
    Project project = Project::create(file);
    ImportOptions o;
    o.session = kSession;
    o.source = "prefill.csv";
    o.uncertainty = false;
    const std::vector<tnav::ReferencePoint> refs{{"R1", {45.002, 126.003, 210}, 0.05}};
    project.import(rows, refs, o);
    auto s = std::make_unique<Survey>(Survey{std::move(project)});
    s->next_time = 1.8e9 + 0.5 * static_cast<double>(n) + 10;
    it = g_surveys.emplace(n, std::move(s)).first;
  }
  return *it->second;
}

// One shot as the shell stores it (SurveyShell::store): a one-sighting import with the session's
// model and the shot's reported sigmas, then the observation id and the target read back.
void store_shot(benchmark::State& state, Survey& s, tnav::SightingKind kind)
{
  tnav::Sighting sighting;
  sighting.kind = kind;
  sighting.name = kind == tnav::SightingKind::target ? "S" + std::to_string(s.shots) : "R1";
  sighting.line = ++s.shots;
  sighting.observation = observation(s.next_time, s.rng);
  s.next_time += 1;
  tnav::ShotSigma reported;
  reported.east = 0.02;
  reported.north = 0.02;
  reported.up = 0.05;
  reported.heading = 0.05;
  reported.pitch = 0.02;
  ImportOptions o;
  o.session = kSession;
  o.source = "survey";
  o.sensor_model = tnav::SensorModel::paper();
  o.reported = std::span(&reported, 1);
  s.project.import(std::span(&sighting, 1), {}, o);
  const std::optional<std::int64_t> id = s.project.last_observation_id(kSession);
  if (!id)
  {
    state.SkipWithError("the shot was stored but its id cannot be read back");
    return;
  }
  const std::optional<tnav::storage::TargetRow> target = s.project.target(*id);
  if (kind == tnav::SightingKind::target && (!target || target->name != sighting.name))
  {
    state.SkipWithError("the shot was stored but its target cannot be read back");
    return;
  }
  benchmark::DoNotOptimize(target);
}

void BM_SurveyShot(benchmark::State& state)
{
  Survey& s = survey(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state)
  {
    store_shot(state, s, tnav::SightingKind::target);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

void BM_SurveyReferenceSighting(benchmark::State& state)
{
  Survey& s = survey(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state)
  {
    store_shot(state, s, tnav::SightingKind::reference);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

// The shell's `status`: the sessions with their counts.
void BM_SurveyStatus(benchmark::State& state)
{
  Survey& s = survey(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(s.project.sessions());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

} // namespace

int main(int argc, char** argv)
{
  std::vector<char*> args = tnav::bench::take_n_option(argc, argv, g_n);
  int n_args = static_cast<int>(args.size());
  for (auto* b : {benchmark::RegisterBenchmark("BM_SurveyShot", BM_SurveyShot),
         benchmark::RegisterBenchmark("BM_SurveyReferenceSighting", BM_SurveyReferenceSighting),
         benchmark::RegisterBenchmark("BM_SurveyStatus", BM_SurveyStatus)})
  {
    b->Arg(static_cast<int64_t>(kSmall))->Arg(static_cast<int64_t>(g_n))->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  benchmark::Initialize(&n_args, args.data());
  std::printf("method: a session prefilled with %zu and with %zu target observations (one bulk import each, before "
              "the clock starts) in a file on %s (journal DELETE, synchronous FULL); each iteration stores one new "
              "shot as the survey shell does (import of 1 sighting with the session's model and reported sigmas, "
              "last_observation_id, target(id)), or reads the sessions (status); wall-clock time; %u hardware "
              "threads\n",
    kSmall, g_n, fs::temp_directory_path().c_str(), std::thread::hardware_concurrency());
  tnav::bench::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto ms = [&](const char* name, std::size_t n) {
    const double rate = reporter.rate[std::string(name) + "/" + std::to_string(n) + "/real_time"];
    return rate > 0 ? 1e3 / rate : 0.0;
  };
  std::printf("\nmilliseconds per call (the median of the repetitions), at %zu and at %zu observations in the "
              "session:\n",
    kSmall, g_n);
  for (const char* name : {"BM_SurveyShot", "BM_SurveyReferenceSighting", "BM_SurveyStatus"})
  {
    const double small = ms(name, kSmall);
    const double large = ms(name, g_n);
    if (small > 0 && large > 0)
    {
      std::printf("  %-28s %9.3f  %9.3f  ratio %.2f\n", name, small, large, large / small);
    }
  }
  g_surveys.clear();
  fs::remove_all(bench_dir());
  benchmark::Shutdown();
  return 0;
}
