#pragma once
/// @file
/// Listing the targets of a session and the track of one: the operation and the one CLI11
/// definition of `tnav targets` and the survey shell's `list` (command.hpp).

#include <tnav/ops/command.hpp>
#include <tnav/ops/crs_output.hpp>

#include <tnav/storage/project.hpp>

#include <nlohmann/json.hpp>

#include <span>
#include <string>

namespace tnav::ops
{

/// The options of `targets` (the shell's `list`), as typed.
struct TargetsOptions
{
  std::string file;    ///< subcommand
  std::string session; ///< subcommand
  bool raw = false;
  bool json = false;
  std::string track;
  bool shots = false; ///< every shot instead of one row per named target
  CrsOptions crs;     ///< --crs, --geoid, --strict-crs
};

/// The definition of `targets`: --raw, --json and --track; the subcommand adds FILE and --session.
/// The shell's `list` is the same command with the survey's own table (it also lists the
/// reference points).
void define_targets(CLI::App& cmd, TargetsOptions& options, Front front);

/// `targets --shots --json`'s array: `target_json` of each shot, with its station, residual and flag.
/// With `crs` active, each object also has "crs" and "geoid" (crs_output.hpp).
[[nodiscard]] nlohmann::ordered_json targets_json(
  std::span<const storage::TargetRow> rows, const CrsOutput* crs = nullptr);
/// `targets --json`'s array: `named_target_json` of each named target, in order.
[[nodiscard]] nlohmann::ordered_json targets_json(
  std::span<const storage::NamedTarget> targets, const CrsOutput* crs = nullptr);
/// The named targets as a table (`targets`, the shell's `list`); with `crs` active, with the
/// coordinates in the CRS and the height above the geoid.
[[nodiscard]] std::string targets_table(std::span<const storage::NamedTarget> targets, const CrsOutput* crs = nullptr);

/// Prints the track of target `name` in `session`: its shots under their current name (calibrated
/// unless `raw`), each under its own model (the rows' derived shots), filtered and smoothed in the
/// session's frame; a table, or one JSON object. Throws tnav::Error when no target has that name.
void print_track(const storage::Project& project, const storage::SessionInfo& session, const std::string& name,
  bool raw, bool json, const CrsOutput* crs = nullptr);

/// `tnav targets`: the session's targets as a table or JSON, or the track of one.
void run_targets(const storage::Project& project, const storage::SessionInfo& session, const TargetsOptions& options);

} // namespace tnav::ops
