#pragma once
/// @file
/// What separates two targets, or every pair: the operation and the one CLI11 definition of
/// `tnav measure` and the survey shell's `measure` (command.hpp). The figures are those of
/// measure_report.hpp (`measure_json`, `print_measure`) and core pairs.hpp, from the stored rows.

#include <tnav/ops/command.hpp>
#include <tnav/ops/crs_output.hpp>

#include <tnav/storage/project.hpp>

#include <cstdint>
#include <string>

namespace tnav::ops
{

/// The options of `measure`, as typed.
struct MeasureOptions
{
  std::string file;    ///< subcommand
  std::string session; ///< subcommand
  std::string a;
  std::string b;
  bool all = false;
  bool json = false;
  std::int64_t limit = -1; ///< --limit N with --all: the first N pairs (-1: not given)
  CrsOptions crs;          ///< --crs, --geoid, --strict-crs: of the two ends of one pair
};

/// `measure --all` without --limit measures at most this many pairs (1415 targets); above it, it
/// asks for --limit N or two targets instead of running for hours.
inline constexpr std::uint64_t kMeasureAllPairLimit = 1'000'000;

/// The definition of `measure`: A, B, --all and --json; the subcommand adds FILE and --session.
void define_measure(CLI::App& cmd, MeasureOptions& options, Front front);

/// Measures from A to B (their latest fixes), or every pair of targets with --all, in `session`
/// of `project`, and prints it: a table, or with --json one object (an array with --all). --all
/// streams: the pairs (1-2, 1-3, ..., 2-3, ...) are computed a block at a time and written as
/// text a megabyte at a time, the targets read a chunk at a time (Project::for_each_named_chunk);
/// above kMeasureAllPairLimit pairs it needs --limit N (a UsageError otherwise).
void run_measure(const storage::Project& project, const std::string& session, const MeasureOptions& options);

} // namespace tnav::ops
