#pragma once
/// @file
/// Changes to the shots of a session: renaming a target (the one CLI11 definition of `tnav rename`
/// and the survey shell's `rename`, command.hpp), deleting and restoring a shot or sighting of any
/// run (`tnav delete` / `tnav restore` and the shell's `delete` / `restore`: a recorded, reversible
/// flag, the observation stays as measured) and removing a shot stored by this run (the shell's
/// `undo`). Each is one operation on the project that every later query, track and export sees.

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

/// The options of `delete` and `restore`, as typed: the shot or sighting by the name of its target
/// or reference point (when that name has one shot that can be deleted, or restored), or by its
/// observation id (`--observation`, as `list --shots --json` / `targets --shots` show it).
struct DeleteOptions
{
  std::string file;    ///< subcommand
  std::string session; ///< subcommand
  std::string name;
  std::int64_t observation = 0; ///< 0: none given
  std::string note;
};

/// The definition of `delete` (`restore` false) or `restore` (true): [NAME] [--observation ID]
/// [--note TEXT]; the subcommand adds FILE and --session.
void define_delete(CLI::App& cmd, DeleteOptions& options, Front front, bool restore);

/// Deletes (or, with `restore`, restores) the shot or sighting the options name in `session`
/// (storage's `set_deleted`: one entry of the deletions log, the named target rewritten) and
/// returns it as it was before. Throws UsageError when the options name none, or more than one, or
/// one that already is deleted (restored).
storage::SightingState delete_shot(
  storage::Project& project, const std::string& session, const DeleteOptions& options, bool restore);

/// Deletes or restores as the options say and prints what it did, e.g. "deleted the shot of T1
/// (observation 4, 2026-12-14T10:00:00Z); 'restore --observation 4' brings it back".
void run_delete(storage::Project& project, const std::string& session, const DeleteOptions& options, bool restore);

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
