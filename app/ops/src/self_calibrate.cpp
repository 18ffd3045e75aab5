// calibrate --method self on a stored session: its static targets shot from several stations
// (and its reference sightings, when there are any) through core's self_calibrate.

#include <tnav/ops/calibrate.hpp>

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/crs_output.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/targets.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/self_calibrate.hpp>
#include <tnav/core/uncertainty.hpp>

#include <fmt/format.h>

#include <limits>
#include <map>
#include <tuple>

namespace tnav::ops
{

SessionCalibration self_calibrate_session(storage::Project& project, const std::string& session, const Unknowns& unknowns,
  const std::optional<SensorModel>& model, std::span<const std::size_t> exclude)
{
  const std::string file = project.file().string();
  const std::string where = file + ", session " + session;
  SessionCalibration out;
  out.model = model.value_or(project.session(session).sensor_model);
  const std::vector<Sighting> sightings = without_lines(project.observations(session), exclude, where);
  // The stations and motions storage found: the named targets of the raw shots.
  const std::vector<storage::TargetRow> rows = project.targets(session, true);
  const std::vector<storage::NamedTarget> named = storage::name_targets(rows);
  // The lines of the target shots, from the raw observations (a shot is its name, time and
  // measurements).
  using Key = std::tuple<std::string, double, double, double, double>;
  std::map<Key, std::size_t> line_of;
  for (const Sighting& s : sightings)
  {
    if (s.kind == SightingKind::target)
    {
      line_of.emplace(Key{s.name, s.observation.time, s.observation.range, s.observation.attitude.heading,
                        s.observation.attitude.pitch},
        s.line);
    }
  }
  std::vector<SelfShot> shots;
  std::vector<std::string> moving;
  for (const storage::NamedTarget& t : named)
  {
    if (t.estimate.motion == Motion::moving)
    {
      moving.push_back(t.name);
      continue;
    }
    for (const std::size_t i : t.rows)
    {
      const storage::TargetRow& r = rows[i];
      const Observation& o = r.observation;
      const auto it = line_of.find(Key{r.name, o.time, o.range, o.attitude.heading, o.attitude.pitch});
      shots.push_back({o, r.name, r.station, it == line_of.end() ? 0 : it->second});
    }
  }
  // Reference sightings join with their known coordinates, each at the station nearest it.
  std::vector<ReferencePoint> references;
  for (const storage::StoredReference& r : project.references(session))
  {
    references.push_back(r.point);
  }
  const std::vector<ReferenceSighting> pairs = pair_references(sightings, references, where);
  check_reference_ranges(pairs, where);
  for (const ReferenceSighting& p : pairs)
  {
    std::int64_t station = 0;
    double nearest = std::numeric_limits<double>::infinity();
    const Vector3 at = to_ecef(p.observation.observer);
    for (const SelfShot& s : shots)
    {
      const double d = (to_ecef(s.observation.observer) - at).norm();
      if (d < nearest)
      {
        nearest = d;
        station = s.station;
      }
    }
    shots.push_back({p.observation, p.name, station, p.line});
  }
  if (shots.empty())
  {
    throw Error(fmt::format("{}: session '{}' has no shots of static targets to self-calibrate with (expected the "
                            "same targets shot from two or more stations)",
      file, session));
  }
  SelfCalibration self;
  try
  {
    self = self_calibrate(shots, references, unknowns, out.model);
  }
  catch (const ParseError& e)
  {
    throw Error(fmt::format("{}: {}", where, e.what()));
  }
  out.result = self.result;
  out.extra["stations"] = self.stations;
  out.extra["reference_points"] = self.reference_points;
  out.extra["common_targets"] = self.targets.size() - self.reference_points;
  out.extra["single_station_targets"] = self.single_station;
  out.extra["moving_targets"] = moving;
  out.extra["unobservable"] = self.unobservable;
  if (!out.result.calibration.stations.empty())
  {
    // Each station with its own height offset: storage corrects each shot by its station's.
    nlohmann::ordered_json own = nlohmann::ordered_json::array();
    for (const StationCalibration& sc : out.result.calibration.stations)
    {
      own.push_back(to_json(sc));
    }
    out.extra["station_calibrations"] = own;
  }
  store_session_calibration(project, session, out);
  // The session's targets under the calibration just stored, each with the stations it was shot
  // from: the objects `targets --json` prints, from the same estimate (storage name_targets), and
  // not the adjustment's own estimates of them, so that every door gives one position and one CE90
  // a target. (Left out of the stored report: the targets change with every later import.)
  std::map<std::string, std::size_t> stations_of;
  for (const SelfTarget& t : self.targets)
  {
    if (!t.reference)
    {
      stations_of[t.name] = t.stations;
    }
  }
  const CrsOutput crs(with_session_crs({}, project, project.session(session)));
  nlohmann::ordered_json targets =
    targets_json(project.named_targets(session, false), crs.active() ? &crs : nullptr);
  for (nlohmann::ordered_json& j : targets)
  {
    const auto it = stations_of.find(j["name"].get<std::string>());
    j["stations"] = it == stations_of.end() ? 0 : it->second;
  }
  out.extra["targets"] = std::move(targets);
  return out;
}

} // namespace tnav::ops
