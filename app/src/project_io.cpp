#include "project_io.hpp"

#include "output.hpp"

#include <tnav/core/calibration.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/time.hpp>

#include <map>

namespace tnav::app
{

storage::Project open_project(const std::string& file, bool write)
{
  return storage::Project::open(file, write ? storage::OpenMode::read_write : storage::OpenMode::read_only);
}

nlohmann::ordered_json target_json(const storage::TargetRow& t)
{
  const auto optional = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nullptr; };
  return {
    {"name", t.name},
    {"session", t.session},
    {"time", format_time_iso8601(t.time)},
    {"lat", t.position.lat},
    {"lon", t.position.lon},
    {"h", t.position.h},
    {"enu", json_array(t.enu)},
    {"ce90", optional(t.ce90)},
    {"le90", optional(t.le90)},
    {"sep", optional(t.sep)},
    {"calibrated", t.calibrated},
    {"calibration_id", t.calibration_id ? nlohmann::ordered_json(*t.calibration_id) : nullptr},
  };
}

std::vector<NamedTrack> tracks_of(std::span<const Sighting> sightings, const Geodetic& origin,
  const std::string& session)
{
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<Sighting>> shots;
  for (const Sighting& s : sightings)
  {
    if (s.kind != SightingKind::target)
    {
      continue;
    }
    const auto [it, inserted] = index.emplace(s.name, shots.size());
    if (inserted)
    {
      shots.emplace_back();
    }
    shots[it->second].push_back(s);
  }
  std::vector<NamedTrack> out;
  const LocalFrame frame(origin);
  for (const std::vector<Sighting>& mine : shots)
  {
    if (mine.size() < 2)
    {
      continue;
    }
    try
    {
      out.push_back({session, mine.front().name, false, origin, track_target(mine, frame)});
    }
    catch (const Error&)
    {
      // Two shots at one time: not a track the filter can follow (see the header).
    }
  }
  return out;
}

std::vector<NamedTrack> session_tracks(const storage::Project& project, const storage::SessionInfo& session, bool raw)
{
  std::vector<Sighting> shots = project.observations(session.name);
  const auto calibration = raw ? std::nullopt : project.active_calibration(session.name);
  if (calibration)
  {
    for (Sighting& s : shots)
    {
      s.observation = apply(calibration->calibration, s.observation);
    }
  }
  std::vector<NamedTrack> tracks = tracks_of(shots, session.origin, session.name);
  for (NamedTrack& t : tracks)
  {
    t.calibrated = calibration.has_value();
  }
  return tracks;
}

} // namespace tnav::app
