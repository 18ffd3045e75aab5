#pragma once
/// @file
/// Changes to the shots of a session: renaming a target (the one CLI11 definition of `tnav rename`
/// and the survey shell's `rename`, command.hpp) and removing a stored shot (the shell's `undo`).
/// Each is one operation on the project that every later query, track and export sees.

#include <tnav/ops/command.hpp>

#include <tnav/core/io/csv.hpp>
#include <tnav/storage/project.hpp>

#include <cstdint>
#include <string>

namespace tnav::ops
{

/// The options of `rename`, as typed.
struct RenameOptions
{
  std::string file;    ///< subcommand
  std::string session; ///< subcommand
  std::string from;
  std::string to;
};

/// The definition of `rename`: OLD and NEW; the subcommand adds FILE and --session.
void define_rename(CLI::App& cmd, RenameOptions& options, Front front);

/// Gives every target named `from` in `session` the name `to` (the raw observations keep the name
/// they were shot under) and returns how many shots it covers. Throws UsageError when the session
/// has no target by that name, or `to` is empty or taken (storage's `rename_target`).
std::int64_t rename_target(
  storage::Project& project, const std::string& session, const std::string& from, const std::string& to);

/// Renames as the options say and prints "target OLD is now NEW".
void run_rename(storage::Project& project, const std::string& session, const RenameOptions& options);

/// A shot or reference sighting stored by this run, which `undo` may remove.
struct StoredShot
{
  std::int64_t observation_id = 0;
  std::string name; ///< the target's current name (a rename follows it)
  SightingKind kind = SightingKind::target;
};

/// Removes `shot` from the project (its observation, target and observer position, one
/// transaction) and prints what was removed. Throws tnav::Error when it is no longer there.
void remove_shot(storage::Project& project, const StoredShot& shot);

} // namespace tnav::ops
