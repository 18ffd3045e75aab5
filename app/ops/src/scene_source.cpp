#include <tnav/ops/scene_source.hpp>

#include <tnav/ops/project_io.hpp>

#include <tnav/core/calibration.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/positioning.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <span>

namespace tnav::ops
{
namespace
{

std::string lower_extension(const std::filesystem::path& p)
{
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// A track as the scene draws it: the smoothed position at each shot.
viz::SceneTrack scene_track(const NamedTrack& t)
{
  const LocalFrame frame(t.origin);
  viz::SceneTrack out;
  out.name = t.name;
  for (const TrackEpoch& e : t.track.smoothed)
  {
    out.points.push_back({e.time, frame.geodetic(e.position_enu())});
  }
  return out;
}

// One station per place the observer stood: a new one whenever the observer moved more than
// 0.5 m from the last one, observation after observation.
class StationFinder
{
public:
  explicit StationFinder(viz::SceneData& scene) : scene_(scene) {}
  // The station of `o`, the next observation.
  std::size_t add(const Observation& o)
  {
    constexpr double kSameStation = 0.5;
    if (!last_ || last_->enu(o.observer).norm() > kSameStation)
    {
      scene_.observers.push_back({o.observer, o.attitude.heading});
      last_.emplace(o.observer);
    }
    return scene_.observers.size() - 1;
  }

private:
  viz::SceneData& scene_;
  std::optional<LocalFrame> last_;
};

// The stations of `observations` (StationFinder). Returns the station of each observation.
std::vector<std::size_t> add_stations(std::span<const Observation> observations, viz::SceneData& scene)
{
  StationFinder stations(scene);
  std::vector<std::size_t> station_of(observations.size());
  for (std::size_t i = 0; i < observations.size(); ++i)
  {
    station_of[i] = stations.add(observations[i]);
  }
  return station_of;
}

// A large session's targets, thinned (kSceneTargetLimit), read a chunk at a time: each named
// target as scene_of_session draws it (its estimate; its last shot's state, raw position, station
// and derived shot; its track), for those kept. The calibrated rows only: with --raw the raw
// positions are drawn, but the shots, covariances and tracks are the calibrated ones.
template <typename StationNear>
void add_thinned_targets(const storage::Project& project, const storage::SessionInfo& session, bool covariances,
  std::size_t in_session, LoadedScene& out, StationNear&& station_near)
{
  viz::SceneData& scene = out.scene;
  constexpr std::size_t kNearKept = kSceneTargetLimit / 2;
  const std::size_t stride = (in_session + kNearKept - 1) / kNearKept;
  std::vector<LocalFrame> places;
  for (const viz::ObserverStation& o : scene.observers)
  {
    places.emplace_back(o.position);
  }
  const std::size_t references_from = places.size();
  for (const viz::ScenePoint& r : scene.references)
  {
    places.emplace_back(r.position);
  }
  const auto near = [&](const Geodetic& p, std::size_t station) {
    if (station < references_from && places[station].enu(p).head<2>().norm() <= kSceneNearRadius)
    {
      return true;
    }
    for (std::size_t k = references_from; k < places.size(); ++k)
    {
      if (places[k].enu(p).head<2>().norm() <= kSceneNearRadius)
      {
        return true;
      }
    }
    return false;
  };
  std::size_t index = 0;
  std::size_t near_kept = 0;
  std::size_t station = 0;
  std::set<std::string> kept;
  project.for_each_named_chunk(session.name, false,
    [&](std::span<const storage::TargetRow> rows, std::span<const storage::NamedTarget> named) {
      kept.clear();
      for (const storage::NamedTarget& n : named)
      {
        const storage::TargetRow& row = rows[n.rows.back()];
        const Geodetic& position = n.estimate.fix.geodetic;
        station = station_near(row.shot.corrected.observer, station);
        const bool close = near_kept < kNearKept && near(position, station);
        if (!close && index++ % stride != 0)
        {
          continue;
        }
        near_kept += close ? 1 : 0;
        viz::SceneTarget t;
        t.name = row.name;
        t.position = position;
        t.state = row.calibrated ? viz::TargetState::calibrated : viz::TargetState::raw;
        if (row.calibrated)
        {
          t.raw_position = locate(row.observation).geodetic;
        }
        t.station = station;
        if (covariances)
        {
          t.covariance_enu = n.estimate.covariance;
        }
        scene.targets.push_back(std::move(t));
        out.target_errors.push_back(n.estimate.errors);
        kept.insert(row.name);
      }
      for (const NamedTrack& t : session_tracks(rows, session))
      {
        if (kept.contains(t.name))
        {
          scene.tracks.push_back(scene_track(t));
        }
      }
      return true;
    });
  scene.targets_in_session = in_session;
  scene.thinned = fmt::format(
    "all within {:.0f} m of a station or reference point, up to {}; 1 in {} beyond", kSceneNearRadius, kNearKept, stride);
}

} // namespace

std::optional<Covariance3> LoadedScene::difference(std::size_t from, std::size_t to) const
{
  if (from >= target_errors.size() || to >= target_errors.size() || from >= scene.targets.size())
  {
    return std::nullopt;
  }
  return difference_covariance(target_errors[from], target_errors[to], LocalFrame(scene.targets[from].position));
}

LoadedScene load_scene(const SceneRequest& request)
{
  const std::string ext = lower_extension(request.source);
  if (ext == ".csv")
  {
    return scene_from_observations_csv(request);
  }
  if (ext == ".gpkg")
  {
    return scene_from_project(request);
  }
  throw UsageError(fmt::format("{}: unknown kind of source (expected an observation file OBS.csv or a project "
                               "file FILE.gpkg)",
    request.source));
}

LoadedScene load_scenes(
  const std::vector<std::string>& sources, const std::vector<std::string>& sessions, const SceneRequest& common)
{
  if (sources.empty())
  {
    throw UsageError("no source to show (expected FILE.gpkg or OBS.csv)");
  }
  if (sources.size() == 1 && sessions.size() <= 1)
  {
    SceneRequest one = common;
    one.source = sources.front();
    one.session = sessions.empty() ? std::string() : sessions.front();
    return load_scene(one);
  }
  if (!common.references.empty() && sources.size() > 1)
  {
    throw UsageError("--references: goes with one observation CSV as the only source (a project keeps its own "
                     "reference points)");
  }
  for (std::size_t i = 0; i < sources.size(); ++i)
  {
    const std::string ext = lower_extension(sources[i]);
    if (ext != ".csv" && ext != ".gpkg")
    {
      throw UsageError(fmt::format("{}: unknown kind of source (expected an observation file OBS.csv or a project "
                                   "file FILE.gpkg)",
        sources[i]));
    }
    for (std::size_t j = 0; j < i; ++j)
    {
      std::error_code ec;
      if (sources[i] == sources[j] || std::filesystem::equivalent(sources[i], sources[j], ec))
      {
        throw UsageError(fmt::format("{}: given twice (each source once; --session S may repeat)", sources[i]));
      }
    }
  }
  std::vector<std::string> names;
  for (const std::string& s : sessions)
  {
    if (std::find(names.begin(), names.end(), s) == names.end())
    {
      names.push_back(s);
    }
  }
  const bool any_project =
    std::any_of(sources.begin(), sources.end(), [](const std::string& f) { return lower_extension(f) == ".gpkg"; });
  if (!names.empty() && !any_project)
  {
    throw UsageError("--session: names sessions of the project files given (with several sources a CSV is shown "
                     "under its file's stem), and there is none");
  }

  // Every project is opened (and each name looked up) before any scene is read: an error names
  // what is missing before anything is drawn.
  struct Source
  {
    std::string file;
    std::optional<storage::Project> project;
    std::vector<storage::SessionInfo> shown;
  };
  std::vector<Source> opened;
  std::vector<bool> found(names.size(), false);
  for (const std::string& file : sources)
  {
    Source src{file, std::nullopt, {}};
    if (lower_extension(file) == ".gpkg")
    {
      src.project.emplace(open_project(file, false));
      if (names.empty())
      {
        src.shown.push_back(choose_session(*src.project, ""));
      }
      else
      {
        const std::vector<storage::SessionInfo> all = src.project->sessions();
        for (std::size_t k = 0; k < names.size(); ++k)
        {
          const auto it =
            std::find_if(all.begin(), all.end(), [&](const storage::SessionInfo& s) { return s.name == names[k]; });
          if (it != all.end())
          {
            src.shown.push_back(*it);
            found[k] = true;
          }
        }
      }
    }
    opened.push_back(std::move(src));
  }
  for (std::size_t k = 0; k < names.size(); ++k)
  {
    if (!found[k])
    {
      std::string where;
      for (const Source& src : opened)
      {
        if (src.project)
        {
          where += fmt::format("{}{} (its sessions: {})", where.empty() ? "" : "; ", src.file, session_list(*src.project));
        }
      }
      throw Error(fmt::format("--session: no session named '{}' in {}", names[k], where));
    }
  }
  for (const Source& src : opened)
  {
    if (src.project && src.shown.empty())
    {
      throw Error(fmt::format("{}: none of the sessions named by --session ({}) is in this project (its sessions: {})",
        src.file, quoted_list(names), session_list(*src.project)));
    }
  }

  std::vector<LoadedScene> scenes;
  std::vector<std::string> files;
  for (const Source& src : opened)
  {
    if (!src.project)
    {
      SceneRequest csv = common;
      csv.source = src.file;
      csv.session.clear();
      scenes.push_back(scene_from_observations_csv(csv));
      files.push_back(src.file);
      continue;
    }
    for (const storage::SessionInfo& session : src.shown)
    {
      scenes.push_back(scene_of_session(*src.project, session, common.raw, common.model.has_value()));
      files.push_back(src.file);
    }
  }
  return merge_scenes(std::move(scenes), files);
}

std::string ground_source(const std::vector<std::string>& sources)
{
  for (const std::string& s : sources)
  {
    if (lower_extension(s) == ".gpkg")
    {
      return s;
    }
  }
  return sources.empty() ? std::string() : sources.front();
}

LoadedScene merge_scenes(std::vector<LoadedScene> scenes, const std::vector<std::string>& files)
{
  LoadedScene out;
  if (scenes.empty())
  {
    return out;
  }
  viz::SceneData& scene = out.scene;
  scene.session = scenes.front().scene.session;
  scene.origin = scenes.front().scene.frame_origin();
  scene.calibration = scenes.front().scene.calibration;

  // Labels: a session's own name, with its file's when two sessions shown have that name.
  std::vector<std::string> label(scenes.size());
  std::map<std::string, int> session_names;
  for (const LoadedScene& s : scenes)
  {
    ++session_names[s.scene.session];
  }
  for (std::size_t k = 0; k < scenes.size(); ++k)
  {
    const std::string file = k < files.size() ? std::filesystem::path(files[k]).filename().string() : std::string();
    label[k] = session_names[scenes[k].scene.session] > 1 ? fmt::format("{}, {}", scenes[k].scene.session, file)
                                                           : scenes[k].scene.session;
    scene.sessions.push_back({scenes[k].scene.session, file, scenes[k].scene.calibration});
  }
  // The names that occur in more than one session (counted once a session).
  const auto repeated = [&](auto&& names_of) {
    std::map<std::string, int> count;
    for (const LoadedScene& s : scenes)
    {
      std::set<std::string> own;
      names_of(s.scene, own);
      for (const std::string& n : own)
      {
        ++count[n];
      }
    }
    std::set<std::string> out_names;
    for (const auto& [n, c] : count)
    {
      if (c > 1)
      {
        out_names.insert(n);
      }
    }
    return out_names;
  };
  const std::set<std::string> repeated_targets = repeated([](const viz::SceneData& d, std::set<std::string>& own) {
    for (const viz::SceneTarget& t : d.targets)
    {
      own.insert(t.name);
    }
    for (const viz::SceneTrack& t : d.tracks)
    {
      own.insert(t.name);
    }
  });
  const std::set<std::string> repeated_references = repeated([](const viz::SceneData& d, std::set<std::string>& own) {
    for (const viz::ScenePoint& r : d.references)
    {
      own.insert(r.name);
    }
  });

  std::map<std::pair<std::size_t, std::int64_t>, std::int64_t> setups; // (session, set-up) -> new set-up
  for (std::size_t k = 0; k < scenes.size(); ++k)
  {
    viz::SceneData& d = scenes[k].scene;
    const auto shown = [&](const std::string& name, const std::set<std::string>& repeats) {
      return repeats.contains(name) ? fmt::format("{} ({})", name, label[k]) : name;
    };
    const std::size_t station_base = scene.observers.size();
    for (viz::ObserverStation& o : d.observers)
    {
      o.session = k;
      scene.observers.push_back(o);
    }
    for (viz::ScenePoint& r : d.references)
    {
      r.session = k;
      r.name = shown(r.name, repeated_references);
      scene.references.push_back(std::move(r));
    }
    for (viz::SceneTarget& t : d.targets)
    {
      t.session = k;
      t.name = shown(t.name, repeated_targets);
      t.station = t.station < d.observers.size() ? station_base + t.station : std::numeric_limits<std::size_t>::max();
      scene.targets.push_back(std::move(t));
    }
    for (viz::SceneTrack& t : d.tracks)
    {
      t.session = k;
      t.name = shown(t.name, repeated_targets);
      scene.tracks.push_back(std::move(t));
    }
    for (EstimateErrors& e : scenes[k].target_errors)
    {
      for (SharedError& x : e.shared)
      {
        const auto [it, inserted] =
          setups.emplace(std::pair(k, x.setup), static_cast<std::int64_t>(setups.size()) + 1);
        x.setup = it->second;
      }
      out.target_errors.push_back(std::move(e));
    }
  }
  // A thinned session (large): the scene says how many targets the sessions hold together.
  std::size_t in_sessions = 0;
  for (const LoadedScene& s : scenes)
  {
    in_sessions += std::max(s.scene.targets_in_session, s.scene.targets.size());
    if (s.scene.targets_in_session > s.scene.targets.size() && scene.thinned.empty())
    {
      scene.thinned = s.scene.thinned;
    }
  }
  if (in_sessions > scene.targets.size())
  {
    scene.targets_in_session = in_sessions;
  }
  return out;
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

  std::vector<Observation> observations;
  observations.reserve(sightings.size());
  for (const Sighting& s : sightings)
  {
    observations.push_back(s.observation);
  }
  const std::vector<std::size_t> station_of = add_stations(observations, scene);

  // Targets by name, in order of first appearance; the last row of a name is its target.
  std::map<std::string, std::size_t> target_index;
  std::map<std::string, std::size_t> reference_index;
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
      out.target_errors.push_back({});
    }
    viz::SceneTarget& t = scene.targets[it->second];
    t.name = s.name;
    t.position = fix.geodetic;
    t.state = viz::TargetState::raw;
    t.station = station_of[i];
    // A CSV is one set-up with nothing calibrated: every shot under the model asked for.
    const DerivedShot shot{s.observation, request.model.value_or(SensorModel::paper())};
    t.covariance_enu.reset();
    if (request.model)
    {
      t.covariance_enu = shot_covariance(shot);
    }
    out.target_errors[it->second] = shot_errors(shot_terms(shot, 0));
  }
  for (const auto& [name, position] : known)
  {
    if (!reference_index.contains(name))
    {
      scene.references.push_back({name, position});
    }
  }
  // Tracks: the smoothed track of each moving target (tracks_of: given moving, or decided so).
  const std::vector<SensorModel> models(sightings.size(), request.model.value_or(SensorModel::paper()));
  for (const NamedTrack& t : tracks_of(sightings, models, {}, scene.frame_origin(), scene.session))
  {
    scene.tracks.push_back(scene_track(t));
  }
  return out;
}

LoadedScene scene_from_project(const SceneRequest& request)
{
  if (!request.references.empty())
  {
    throw UsageError(fmt::format("--references: {} is a project file, which keeps its own reference points "
                                 "(--references is for observation CSVs)",
      request.source));
  }
  const storage::Project project = open_project(request.source, false);
  const storage::SessionInfo session = choose_session(project, request.session);
  return scene_of_session(project, session, request.raw, request.model.has_value());
}

LoadedScene scene_of_session(
  const storage::Project& project, const storage::SessionInfo& session, bool raw, bool covariances)
{
  LoadedScene out;
  viz::SceneData& scene = out.scene;
  scene.session = session.name;
  scene.origin = session.origin;
  const std::optional<storage::StoredCalibration> calibration = project.active_calibration(session.name);
  if (calibration)
  {
    const Calibration& c = calibration->calibration;
    scene.calibration = fmt::format("{}: heading {:+.3f}°, pitch {:+.3f}°, range x{:.5f}, RMS {:.2f} m{}",
      calibration->method, c.heading_bias, c.pitch_bias, c.range_scale, calibration->residual_rms_m,
      c.stations.empty() ? std::string()
                         : fmt::format("; {} set-up(s) with their own", c.stations.size()));
  }
  else
  {
    scene.calibration = "uncalibrated";
  }
  const bool corrected = calibration && !raw;

  // Stations from every observation of the session (targets and references), where the observer
  // stood after the calibration's position offset (unless raw).
  // Read a chunk at a time: a large session's observations are not held.
  // A calibration with set-ups of its own moves each set-up's observer by its own offset: the
  // set-up of each observation, in the order the chunks read them (every one, deleted or not).
  const std::vector<std::int64_t> setups = corrected && !calibration->calibration.stations.empty()
                                             ? project.observation_stations(session.name, true)
                                             : std::vector<std::int64_t>{};
  std::size_t read = 0;
  StationFinder stations(scene);
  project.for_each_observation_chunk(session.name, [&](std::span<const Sighting> sightings) {
    for (const Sighting& s : sightings)
    {
      const std::int64_t setup = read < setups.size() ? setups[read] : 0;
      ++read;
      (void)stations.add(corrected ? apply(calibration->calibration, s.observation, setup) : s.observation);
    }
    return true;
  });
  const auto station_near = [&scene](const Geodetic& observer, std::size_t hint) {
    // The station within 0.5 m of the observer (the one of the previous target first: most
    // targets of a station are consecutive).
    if (hint < scene.observers.size() && LocalFrame(scene.observers[hint].position).enu(observer).norm() <= 0.5)
    {
      return hint;
    }
    const LocalFrame here(observer);
    for (std::size_t k = 0; k < scene.observers.size(); ++k)
    {
      if (here.enu(scene.observers[k].position).norm() <= 0.5)
      {
        return k;
      }
    }
    return scene.observers.size(); // no line of sight
  };

  for (const storage::StoredReference& r : project.references(session.name))
  {
    scene.references.push_back({r.point.name, r.point.position});
  }

  const auto in_session = static_cast<std::size_t>(project.named_target_count(session.name));
  if (in_session > kSceneTargetLimit)
  {
    add_thinned_targets(project, session, covariances, in_session, out, station_near);
    return out;
  }

  // Targets by name, in order of first appearance; the last fix of a name is its target, with its
  // raw position beside. Their covariances, measurements and tracks are those of the rows' derived
  // shots (of the raw rows, the same in the same order, when `raw`).
  const std::vector<storage::TargetRow> rows = project.targets(session.name);
  const std::vector<storage::TargetRow> raw_rows = raw ? project.targets(session.name, true) : std::vector<storage::TargetRow>{};
  const std::vector<storage::TargetRow>& shown = raw ? raw_rows : rows;
  std::map<std::string, std::size_t> index;
  std::size_t station = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
  {
    const storage::TargetRow& row = rows[i];
    const DerivedShot& shot = shown[i].shot;
    const auto [it, inserted] = index.emplace(row.name, scene.targets.size());
    if (inserted)
    {
      scene.targets.push_back({});
      out.target_errors.push_back({});
    }
    viz::SceneTarget& t = scene.targets[it->second];
    t.name = row.name;
    t.position = row.position;
    t.state = row.calibrated ? viz::TargetState::calibrated : viz::TargetState::raw;
    t.raw_position.reset();
    if (row.calibrated)
    {
      t.raw_position = locate(row.observation).geodetic;
    }
    station = station_near(shot.corrected.observer, station);
    t.station = station;
    t.covariance_enu.reset();
    if (covariances)
    {
      t.covariance_enu = shot_covariance(shot);
    }
  }

  // Each name at its estimate (storage name_targets: adjusted if static, latest smoothed fix if
  // moving), as `targets` lists it; names come in the same order of first appearance.
  const std::vector<storage::NamedTarget> named = storage::name_targets(rows);
  const std::vector<storage::NamedTarget> named_shown = raw ? storage::name_targets(shown) : std::vector<storage::NamedTarget>{};
  for (std::size_t k = 0; k < named.size() && k < scene.targets.size(); ++k)
  {
    scene.targets[k].position = named[k].estimate.fix.geodetic;
    out.target_errors[k] = (raw ? named_shown[k] : named[k]).estimate.errors;
    if (covariances)
    {
      scene.targets[k].covariance_enu = (raw ? named_shown[k] : named[k]).estimate.covariance;
    }
  }
  for (const NamedTrack& t : session_tracks(shown, session))
  {
    scene.tracks.push_back(scene_track(t));
  }
  return out;
}

LoadedScene scene_of_session(
  const storage::Project& project, const std::string& session, bool raw, bool covariances)
{
  for (const storage::SessionInfo& s : project.sessions())
  {
    if (s.name == session)
    {
      return scene_of_session(project, s, raw, covariances);
    }
  }
  LoadedScene out;
  out.scene.session = session;
  out.scene.calibration = "no shots yet";
  return out;
}

} // namespace tnav::ops
