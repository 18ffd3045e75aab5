#include <tnav/ops/project_io.hpp>

#include <tnav/ops/output.hpp>

#include <tnav/core/calibration.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/time.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <map>

namespace tnav::ops
{

storage::Project open_project(const std::string& file, bool write)
{
  try
  {
    return storage::Project::open(file, write ? storage::OpenMode::read_write : storage::OpenMode::read_only);
  }
  catch (const storage::StorageError& e)
  {
    // A migration that failed leaves the copy it made first (Project::open): say where it is.
    for (int version = 1; write && version < storage::kSchemaVersion; ++version)
    {
      const std::string backup = fmt::format("{}.schema{}.bak", file, version);
      std::error_code ec;
      if (std::filesystem::is_regular_file(backup, ec))
      {
        throw storage::StorageError(fmt::format("{}; the file is left as it was, and the copy made before migrating "
                                                "it from schema {} is kept as {}",
          e.what(), version, backup));
      }
    }
    throw;
  }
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

storage::SessionInfo choose_session(const storage::Project& project, const std::string& requested)
{
  if (!requested.empty())
  {
    return project.session(requested); // throws, listing the sessions there are
  }
  std::vector<storage::SessionInfo> sessions = project.sessions();
  const std::string file = project.file().string();
  if (sessions.empty())
  {
    throw Error(fmt::format("{}: the project has no session yet (tnav import {} OBS.csv adds one)", file, file));
  }
  if (sessions.size() > 1)
  {
    std::string names;
    for (const storage::SessionInfo& s : sessions)
    {
      names += (names.empty() ? "'" : ", '") + s.name + "'";
    }
    throw UsageError(
      fmt::format("{}: the project has {} sessions ({}): choose one with --session S", file, sessions.size(), names));
  }
  return std::move(sessions.front());
}

std::vector<NamedTrack> tracks_of(std::span<const Sighting> sightings, std::span<const SensorModel> models,
  const Geodetic& origin, const std::string& session)
{
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<Sighting>> shots;
  std::vector<std::vector<SensorModel>> shot_models;
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Sighting& s = sightings[i];
    if (s.kind != SightingKind::target)
    {
      continue;
    }
    const auto [it, inserted] = index.emplace(s.name, shots.size());
    if (inserted)
    {
      shots.emplace_back();
      shot_models.emplace_back();
    }
    shots[it->second].push_back(s);
    if (!models.empty())
    {
      shot_models[it->second].push_back(models[i]);
    }
  }
  std::vector<NamedTrack> out;
  const LocalFrame frame(origin);
  for (std::size_t k = 0; k < shots.size(); ++k)
  {
    if (shots[k].size() < 2)
    {
      continue;
    }
    try
    {
      out.push_back({session, shots[k].front().name, false, origin, track_target(shots[k], shot_models[k], frame)});
    }
    catch (const Error&)
    {
      // Two shots at one time: not a track the filter can follow (see the header).
    }
  }
  return out;
}

std::vector<NamedTrack> session_tracks(std::span<const storage::TargetRow> rows, const storage::SessionInfo& session)
{
  std::vector<Sighting> shots;
  std::vector<SensorModel> models;
  bool calibrated = false;
  for (const storage::TargetRow& r : rows)
  {
    if (r.session_id != session.id)
    {
      continue;
    }
    shots.push_back({r.shot.corrected, SightingKind::target, r.name, 0});
    models.push_back(r.shot.model);
    calibrated = calibrated || r.calibrated;
  }
  std::vector<NamedTrack> tracks = tracks_of(shots, models, session.origin, session.name);
  for (NamedTrack& t : tracks)
  {
    t.calibrated = calibrated;
  }
  return tracks;
}

std::vector<NamedTrack> session_tracks(const storage::Project& project, const storage::SessionInfo& session, bool raw)
{
  return session_tracks(project.targets(session.name, raw), session);
}

} // namespace tnav::ops
