#include <tnav/ops/edit.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/time.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <iterator>
#include <span>
#include <vector>

namespace tnav::ops
{

void define_rename(CLI::App& cmd, RenameOptions& o, Front front)
{
  cmd.description("Rename a target: every shot of it, in the targets, measures, tracks and exports (the raw "
                  "observations keep the name they were shot under)");
  add_project_arguments(cmd, o.file, o.session, front);
  cmd.add_option("OLD", o.from, "The target's name now")->required();
  cmd.add_option("NEW", o.to, "Its new name (not one of another target or a reference point)")->required();
}

std::int64_t rename_target(
  storage::Project& project, const std::string& session, const std::string& from, const std::string& to)
{
  const std::vector<storage::SessionInfo> sessions = project.sessions();
  const bool exists =
    std::any_of(sessions.begin(), sessions.end(), [&](const storage::SessionInfo& s) { return s.name == session; });
  const std::int64_t n = exists ? project.rename_target(session, from, to) : 0;
  if (n == 0)
  {
    throw UsageError(fmt::format("no target named '{}' in session '{}'", from, session));
  }
  return n;
}

void run_rename(storage::Project& project, const std::string& session, const RenameOptions& o)
{
  (void)rename_target(project, session, o.from, o.to);
  std::cout << fmt::format("target {} is now {}\n", o.from, o.to);
}

void define_delete(CLI::App& cmd, DeleteOptions& o, Front front, bool restore)
{
  cmd.description(restore ? "Restore a deleted shot or sighting: it counts again in its target, measures, tracks, "
                            "exports and the next calibration"
                          : "Delete a shot or sighting of any run: it is left out of its target, measures, tracks, "
                            "exports and the next calibration (the observation stays as measured; restore undoes it)");
  add_project_arguments(cmd, o.file, o.session, front);
  cmd.add_option("NAME", o.name,
    restore ? "The target or reference point whose one deleted shot or sighting to restore"
            : "The target or reference point whose one shot or sighting to delete");
  cmd.add_option("--observation", o.observation,
       "The shot or sighting by its observation id (as targets --shots lists it), when NAME has several")
    ->type_name("ID");
  cmd.add_option("--note", o.note, restore ? "Why, kept with the restore" : "Why, kept with the deletion")
    ->type_name("TEXT");
}

namespace
{

std::string kind_word(const storage::SightingState& s)
{
  return s.kind == SightingKind::target ? "shot" : "sighting";
}

std::string observation_list(std::span<const storage::SightingState> some)
{
  std::string out;
  for (const storage::SightingState& s : some)
  {
    out += fmt::format("{}{}", out.empty() ? "" : ", ", s.observation_id);
  }
  return out;
}

} // namespace

storage::SightingState delete_shot(
  storage::Project& project, const std::string& session, const DeleteOptions& o, bool restore)
{
  const std::string_view verb = restore ? "restore" : "delete";
  if (o.name.empty() == (o.observation == 0))
  {
    throw UsageError(fmt::format("{}: give the target's (or reference point's) NAME or --observation ID, one of the "
                                 "two",
      verb));
  }
  const std::vector<storage::SessionInfo> sessions = project.sessions();
  if (std::none_of(sessions.begin(), sessions.end(), [&](const storage::SessionInfo& s) { return s.name == session; }))
  {
    throw UsageError(fmt::format("session '{}' has no shots yet (expected a shot or sighting to {})", session, verb));
  }
  storage::SightingState chosen;
  if (o.observation != 0)
  {
    const std::optional<storage::SightingState> found = project.sighting(o.observation);
    if (!found || found->session != session)
    {
      throw UsageError(fmt::format("observation {} is not a shot or sighting of session '{}' (expected an id that "
                                   "targets --shots lists)",
        o.observation, session));
    }
    chosen = *found;
    if (chosen.deleted != restore)
    {
      throw UsageError(fmt::format("the {} of {} (observation {}) is {} (expected one that is{})", kind_word(chosen),
        chosen.name, chosen.observation_id, restore ? "not deleted" : "already deleted", restore ? "" : " not"));
    }
  }
  else
  {
    const std::vector<storage::SightingState> named = project.sightings_named(session, o.name);
    if (named.empty())
    {
      throw UsageError(fmt::format("no target or reference point named '{}' in session '{}'", o.name, session));
    }
    std::vector<storage::SightingState> open;
    std::copy_if(named.begin(), named.end(), std::back_inserter(open),
      [&](const storage::SightingState& s) { return s.deleted == restore; });
    if (open.empty())
    {
      throw UsageError(restore ? fmt::format("no shot or sighting of '{}' is deleted (nothing to restore)", o.name)
                               : fmt::format("every shot or sighting of '{}' is deleted already (observations {})",
                                   o.name, observation_list(named)));
    }
    if (open.size() > 1)
    {
      throw UsageError(fmt::format("'{}' has {} {} (observations {}; expected --observation ID to say which)", o.name,
        open.size(), restore ? "deleted shots or sightings" : "shots or sightings", observation_list(open)));
    }
    chosen = open.front();
  }
  if (!project.set_deleted(chosen.observation_id, !restore, o.note))
  {
    throw Error(fmt::format("observation {} changed while it was {}d", chosen.observation_id, verb));
  }
  return chosen;
}

void run_delete(storage::Project& project, const std::string& session, const DeleteOptions& o, bool restore)
{
  const storage::SightingState s = delete_shot(project, session, o, restore);
  const std::string what = fmt::format("the {} of {} (observation {}, {})", kind_word(s), s.name, s.observation_id,
    format_time_iso8601(s.time));
  if (restore)
  {
    std::cout << fmt::format("restored {}\n", what);
    return;
  }
  std::cout << fmt::format("deleted {}; 'restore --observation {}' brings it back\n", what, s.observation_id);
}

void remove_shot(storage::Project& project, const StoredShot& shot)
{
  if (!project.remove_observation(shot.observation_id))
  {
    throw Error(fmt::format("observation {} ({}) is no longer in the project", shot.observation_id, shot.name));
  }
  std::cout << fmt::format("removed the {} of {} (observation {})\n",
    shot.kind == SightingKind::target ? "shot" : "sighting", shot.name, shot.observation_id);
}

} // namespace tnav::ops
