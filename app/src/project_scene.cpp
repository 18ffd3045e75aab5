#include "project_scene.hpp"

#include <tnav/core/calibration.hpp>
#include <tnav/core/geodesy.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <optional>

namespace tnav::app
{

LoadedScene scene_from_project(const storage::Project& project, const std::string& session, const SensorModel& model)
{
  LoadedScene out;
  viz::SceneData& scene = out.scene;
  scene.session = session;
  bool exists = false;
  for (const storage::SessionInfo& s : project.sessions())
  {
    if (s.name == session)
    {
      exists = true;
      scene.origin = s.origin;
    }
  }
  if (!exists)
  {
    scene.calibration = "no shots yet";
    return out;
  }
  const std::optional<storage::StoredCalibration> cal = project.active_calibration(session);
  scene.calibration = cal ? fmt::format("{}: heading {:+.3f} deg, pitch {:+.3f} deg", cal->method,
                              cal->calibration.heading_bias, cal->calibration.pitch_bias)
                          : std::string("uncalibrated");

  // Stations: a new one whenever the observer moved more than 0.5 m from the last one.
  constexpr double kSameStation = 0.5;
  std::optional<LocalFrame> last;
  const auto station_of = [&](const Observation& o) {
    if (!last || last->enu(o.observer).norm() > kSameStation)
    {
      scene.observers.push_back({o.observer, o.attitude.heading});
      last.emplace(o.observer);
    }
    return scene.observers.size() - 1;
  };
  for (const storage::StoredReference& r : project.references(session))
  {
    scene.references.push_back({r.point.name, r.point.position});
  }
  const std::vector<storage::TargetRow> rows = project.targets(session);
  const std::vector<storage::TargetRow> raw = project.targets(session, true);
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<std::pair<double, Geodetic>>> fixes;
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    const storage::TargetRow& t = rows[i];
    const std::size_t station = station_of(t.observation);
    auto [it, fresh] = index.emplace(t.name, scene.targets.size());
    if (fresh)
    {
      scene.targets.emplace_back();
      out.target_observations.emplace_back();
      fixes.emplace_back();
    }
    viz::SceneTarget& s = scene.targets[it->second];
    s.name = t.name;
    s.position = t.position;
    s.state = t.calibrated ? viz::TargetState::calibrated : viz::TargetState::raw;
    s.raw_position.reset();
    if (t.calibrated && i < raw.size())
    {
      s.raw_position = raw[i].position;
    }
    s.station = station;
    const Observation corrected = cal && t.calibrated ? apply(cal->calibration, t.observation) : t.observation;
    s.covariance_enu = target_covariance(corrected, model);
    out.target_observations[it->second] = corrected;
    fixes[it->second].emplace_back(t.time, t.position);
  }
  for (std::size_t i = 0; i < fixes.size(); ++i)
  {
    if (fixes[i].size() < 2)
    {
      continue;
    }
    viz::SceneTrack track;
    track.name = scene.targets[i].name;
    std::stable_sort(fixes[i].begin(), fixes[i].end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [time, position] : fixes[i])
    {
      track.points.push_back({time, position});
    }
    scene.tracks.push_back(std::move(track));
  }
  return out;
}

} // namespace tnav::app
