#include <tnav/ops/edit.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <iostream>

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
