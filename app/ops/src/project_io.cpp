#include <tnav/ops/project_io.hpp>

#include <tnav/ops/output.hpp>

#include <tnav/core/calibration.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/time.hpp>

#include <tnav/core/named_target.hpp>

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

nlohmann::ordered_json named_target_json(const storage::NamedTarget& t)
{
  const TargetEstimate& e = t.estimate;
  const auto figure = [&](double v) { return t.has_figures ? nlohmann::ordered_json(v) : nullptr; };
  return {
    {"name", t.name},
    {"session", t.session},
    {"time", format_time_iso8601(e.last_time)},
    {"lat", e.fix.geodetic.lat},
    {"lon", e.fix.geodetic.lon},
    {"h", e.fix.geodetic.h},
    {"enu", json_array(t.enu)},
    {"ce90", figure(e.figures.ce90)},
    {"le90", figure(e.figures.le90)},
    {"sep", figure(e.figures.sep50)},
    {"calibrated", t.calibrated},
    {"calibration_id", t.calibration_id ? nlohmann::ordered_json(*t.calibration_id) : nullptr},
    {"motion", to_string(e.motion)},
    {"motion_given", e.motion_given},
    {"shots", e.shots},
    {"used", e.used},
    {"first_time", format_time_iso8601(e.first_time)},
    {"last_time", format_time_iso8601(e.last_time)},
    {"chi_square", e.chi_square},
    {"dof", e.dof},
    {"chi_square_limit", e.chi_square_limit},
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
    throw UsageError(fmt::format(
      "{}: the project has {} sessions ({}): choose one with --session S", file, sessions.size(), session_list(project)));
  }
  return std::move(sessions.front());
}

std::string quoted_list(const std::vector<std::string>& names)
{
  std::string out;
  for (const std::string& n : names)
  {
    out += (out.empty() ? "'" : ", '") + n + "'";
  }
  return out;
}

std::string session_list(const storage::Project& project)
{
  std::vector<std::string> names;
  for (const storage::SessionInfo& s : project.sessions())
  {
    names.push_back(s.name);
  }
  return names.empty() ? "none" : quoted_list(names);
}

std::vector<NamedTrack> tracks_of(std::span<const Sighting> sightings, std::span<const SensorModel> models,
  std::span<const std::int64_t> setups, const Geodetic& origin, const std::string& session)
{
  std::map<std::string, std::size_t> index;
  std::vector<std::vector<TargetShot>> shots;
  std::vector<std::string> names;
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
      names.push_back(s.name);
    }
    shots[it->second].push_back({{s.observation, models.empty() ? SensorModel::paper() : models[i]},
      setups.empty() ? 0 : setups[i], s.line, s.motion});
  }
  std::vector<NamedTrack> out;
  const LocalFrame frame(origin);
  for (std::size_t k = 0; k < shots.size(); ++k)
  {
    if (shots[k].size() < 2)
    {
      continue;
    }
    TargetEstimate e = estimate_target(shots[k], frame);
    if (e.track)
    {
      out.push_back({session, names[k], false, origin, std::move(*e.track)});
    }
  }
  return out;
}

std::vector<NamedTrack> session_tracks(std::span<const storage::TargetRow> rows, const storage::SessionInfo& session)
{
  std::vector<Sighting> shots;
  std::vector<SensorModel> models;
  std::vector<std::int64_t> setups;
  bool calibrated = false;
  for (const storage::TargetRow& r : rows)
  {
    if (r.session_id != session.id)
    {
      continue;
    }
    Sighting s{r.shot.corrected, SightingKind::target, r.name, static_cast<std::size_t>(r.observation_id)};
    s.motion = r.motion;
    shots.push_back(std::move(s));
    models.push_back(r.shot.model);
    setups.push_back(r.setup);
    calibrated = calibrated || r.calibrated;
  }
  std::vector<NamedTrack> tracks = tracks_of(shots, models, setups, session.origin, session.name);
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
