#include "scene_source.hpp"

#include <tnav/core/csv.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace tnav::app
{
namespace
{

std::string lower_extension(const std::filesystem::path& p)
{
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

} // namespace

LoadedScene load_scene(const SceneRequest& request)
{
  const std::string ext = lower_extension(request.source);
  if (ext == ".csv")
  {
    return scene_from_observations_csv(request);
  }
  if (ext == ".gpkg")
  {
    throw UsageError(fmt::format("{}: project files are not readable by this build yet (the storage library "
                                 "is not part of it); give an observation CSV instead",
      request.source));
  }
  throw UsageError(fmt::format("{}: unknown kind of source (expected an observation file OBS.csv or a project "
                               "file FILE.gpkg)",
    request.source));
}

LoadedScene scene_from_observations_csv(const SceneRequest& request)
{
  const std::filesystem::path file(request.source);
  const std::vector<Sighting> sightings = read_observations_csv(file);
  for (const Sighting& s : sightings)
  {
    try
    {
      validate(s.observation);
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{}:{}: {}", file.string(), s.line, e.what()));
    }
  }
  std::map<std::string, Geodetic> known;
  if (!request.references.empty())
  {
    for (const ReferencePoint& r : read_references_csv(std::filesystem::path(request.references)))
    {
      known.emplace(r.name, r.position);
    }
  }

  LoadedScene out;
  viz::SceneData& scene = out.scene;
  scene.session = request.session.empty() ? file.stem().string() : request.session;
  scene.calibration = "none (raw observations from a CSV)";

  // Stations: a new one whenever the observer moved more than 0.5 m from the last one.
  constexpr double kSameStation = 0.5;
  std::vector<std::size_t> station_of(sightings.size());
  std::optional<LocalFrame> last;
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Observation& o = sightings[i].observation;
    if (!last || last->enu(o.observer).norm() > kSameStation)
    {
      scene.observers.push_back({o.observer, o.attitude.heading});
      last.emplace(o.observer);
    }
    station_of[i] = scene.observers.size() - 1;
  }

  // Targets by name, in order of first appearance; the last row of a name is its target.
  std::map<std::string, std::size_t> target_index;
  std::map<std::string, std::size_t> reference_index;
  std::vector<std::vector<std::pair<double, Geodetic>>> fixes;
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Sighting& s = sightings[i];
    const TargetFix fix = locate(s.observation);
    if (s.kind == SightingKind::reference)
    {
      if (!reference_index.contains(s.name))
      {
        reference_index.emplace(s.name, scene.references.size());
        const auto k = known.find(s.name);
        scene.references.push_back({s.name, k != known.end() ? k->second : fix.geodetic});
      }
      continue;
    }
    auto [it, inserted] = target_index.emplace(s.name, scene.targets.size());
    if (inserted)
    {
      scene.targets.push_back({});
      out.target_observations.push_back({});
      fixes.emplace_back();
    }
    viz::SceneTarget& t = scene.targets[it->second];
    t.name = s.name;
    t.position = fix.geodetic;
    t.state = viz::TargetState::raw;
    t.station = station_of[i];
    t.covariance_enu.reset();
    if (request.model)
    {
      t.covariance_enu = target_covariance(s.observation, *request.model);
    }
    out.target_observations[it->second] = s.observation;
    fixes[it->second].emplace_back(s.observation.time, fix.geodetic);
  }
  for (const auto& [name, position] : known)
  {
    if (!reference_index.contains(name))
    {
      scene.references.push_back({name, position});
    }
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
