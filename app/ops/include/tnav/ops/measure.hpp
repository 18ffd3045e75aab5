#pragma once
/// @file
/// What separates two targets, or every pair: the operation and the one CLI11 definition of
/// `tnav measure` and the survey shell's `measure` (command.hpp). The figures are those of
/// measure_report.hpp (`measure_json`, `print_measure`) and core pairs.hpp, from the stored rows.

#include <tnav/ops/command.hpp>

#include <tnav/storage/project.hpp>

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
};

/// The definition of `measure`: A, B, --all and --json; the subcommand adds FILE and --session.
void define_measure(CLI::App& cmd, MeasureOptions& options, Front front);

/// Measures from A to B (their latest fixes), or every pair of targets with --all, in `session`
/// of `project`, and prints it: a table, or with --json one object (an array with --all, written
/// as text a megabyte at a time).
void run_measure(const storage::Project& project, const std::string& session, const MeasureOptions& options);

} // namespace tnav::ops
