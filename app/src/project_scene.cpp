#include "project_scene.hpp"

namespace tnav::app
{

LoadedScene scene_from_project(const storage::Project& project, const std::string& session)
{
  for (const storage::SessionInfo& s : project.sessions())
  {
    if (s.name == session)
    {
      return scene_of_session(project, s, false, true);
    }
  }
  LoadedScene out;
  out.scene.session = session;
  out.scene.calibration = "no shots yet";
  return out;
}

} // namespace tnav::app
