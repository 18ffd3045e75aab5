#include <tnav/ops/calibrate.hpp>

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/crs_output.hpp>
#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <map>
#include <vector>

namespace tnav::ops
{

namespace
{

// The set-up of each of `kept`, a subsequence (in order) of `all`, whose set-ups are `stations`.
std::vector<std::int64_t> stations_of_kept(
  std::span<const Sighting> all, std::span<const std::int64_t> stations, std::span<const Sighting> kept)
{
  std::vector<std::int64_t> out;
  out.reserve(kept.size());
  std::size_t j = 0;
  for (const Sighting& k : kept)
  {
    while (j < all.size() && !(all[j].line == k.line && all[j].name == k.name && all[j].kind == k.kind &&
                               all[j].observation.time == k.observation.time))
    {
      ++j;
    }
    out.push_back(j < all.size() && j < stations.size() ? stations[j++] : 0);
  }
  return out;
}

// Each set-up's own calibration from its reference sightings alone (calibrate_session's
// `per_station`): into `out.result.calibration.stations` where they determine the unknowns, and the
// report's `station_calibrations` and `stations_not_calibrated`.
void calibrate_stations(std::span<const Sighting> sightings, std::span<const std::int64_t> stations,
  std::span<const ReferencePoint> references, CalibrationMethod method, const Unknowns& unknowns,
  const std::string& where, SessionCalibration& out)
{
  std::map<std::int64_t, std::vector<Sighting>> by_station;
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    std::vector<Sighting>& list = by_station[stations[i]];
    if (sightings[i].kind == SightingKind::reference)
    {
      list.push_back(sightings[i]);
    }
  }
  nlohmann::ordered_json own = nlohmann::ordered_json::array();
  nlohmann::ordered_json none = nlohmann::ordered_json::array();
  for (const auto& [station, list] : by_station)
  {
    const std::vector<ReferenceSighting> pairs = pair_references(list, references, where);
    if (pairs.empty())
    {
      if (station != 0)
      {
        none.push_back({{"station", station}, {"sightings", 0}, {"reason", "no reference sightings from it"}});
      }
      continue;
    }
    if (station == 0)
    {
      none.push_back({{"station", nullptr}, {"sightings", pairs.size()},
        {"reason", "the set-up of these sightings is not known (no station began within the station radius at their "
                   "time)"}});
      continue;
    }
    try
    {
      const CalibrationResult r = calibrate(pairs, method, unknowns, out.model);
      const StationCalibration sc = station_calibration(station, r);
      out.result.calibration.stations.push_back(sc);
      nlohmann::ordered_json j = to_json(sc);
      j["sightings"] = pairs.size();
      j["residual_rms_m"] = r.residual_rms_m;
      j["chi_square"] = r.chi_square;
      j["degrees_of_freedom"] = r.degrees_of_freedom;
      j["verdict"] = r.verdict;
      own.push_back(std::move(j));
    }
    catch (const ParseError& e)
    {
      none.push_back({{"station", station}, {"sightings", pairs.size()}, {"reason", e.what()}});
    }
  }
  out.extra["station_calibrations"] = own;
  out.extra["stations_not_calibrated"] = none;
}

} // namespace

SessionCalibration calibrate_session(storage::Project& project, const std::string& session, CalibrationMethod method,
  const Unknowns& unknowns, const std::optional<SensorModel>& model, std::span<const std::size_t> exclude,
  bool per_station)
{
  if (per_station && (method == CalibrationMethod::self || method == CalibrationMethod::track))
  {
    throw UsageError(fmt::format("--per-station goes with --method paper, exact or full (a {} calibration holds for "
                                 "the whole session)",
      to_string(method)));
  }
  if (method == CalibrationMethod::self)
  {
    return self_calibrate_session(project, session, unknowns, model, exclude);
  }
  const std::string file = project.file().string();
  const std::string where = file + ", session " + session;
  SessionCalibration out;
  out.model = model.value_or(project.session(session).sensor_model);
  const std::vector<Sighting> all = project.observations(session);
  const std::vector<Sighting> sightings = without_lines(all, exclude, where);
  std::vector<ReferencePoint> references;
  for (const storage::StoredReference& r : project.references(session))
  {
    references.push_back(r.point);
  }
  const std::vector<ReferenceSighting> pairs = pair_references(sightings, references, where);
  if (pairs.empty())
  {
    throw Error(fmt::format("{}: session '{}' has no sightings of a reference point (expected shots of kind "
                            "'reference' of its reference points to calibrate with)",
      file, session));
  }
  check_reference_ranges(pairs, where);
  out.result = calibrate(pairs, method, unknowns, out.model);
  if (per_station)
  {
    const std::vector<std::int64_t> stations = stations_of_kept(all, project.observation_stations(session), sightings);
    calibrate_stations(sightings, stations, references, method, unknowns, where, out);
  }
  store_session_calibration(project, session, out);
  return out;
}

void store_session_calibration(storage::Project& project, const std::string& session, SessionCalibration& out)
{
  nlohmann::ordered_json report = to_json(out.result);
  for (const auto& [key, value] : out.extra.items())
  {
    report[key] = value;
  }
  report["sensor_model"] = to_json(out.model);
  // The targets' figures after it: the estimated systematic parts replaced by their uncertainty.
  out.calibrated = calibrated_model(out.model, out.result);
  report["calibrated_sensor_model"] = to_json(out.calibrated);
  out.id = project.store_calibration(session, std::string(to_string(out.result.method)), out.result.calibration,
    out.result.residual_rms_m, report.dump(), out.calibrated);
}

nlohmann::ordered_json calibration_json(const SessionCalibration& c, const std::string& session)
{
  nlohmann::ordered_json j = to_json(c.result);
  for (const auto& [k, v] : c.extra.items())
  {
    j[k] = v;
  }
  j["calibration_id"] = c.id;
  j["session"] = session;
  return j;
}

void define_calibrate(CLI::App& cmd, CalibrateOptions& o, Front front)
{
  cmd.description("Estimate the unit's heading and pitch bias (and range scale, observer offset) from sightings of "
                  "known reference points");
  if (front == Front::subcommand)
  {
    cmd.add_option("source", o.source,
         "A project file (stores the calibration and recomputes the session's targets), or an observation CSV with "
         "rows of kind 'reference' (prints the calibration only)")
      ->type_name("FILE.gpkg|OBS.csv")
      ->required();
    cmd.add_option("--session", o.session, "The session to calibrate (project file; default: the only one)")
      ->type_name("S");
    cmd.add_option("--references", o.references,
         "Known reference points, with an observation CSV: name,lat,lon,h[,sigma] (WGS84), or with "
         "--references-crs name,x,y,z[,sigma]")
      ->type_name("REF.csv");
    add_references_crs_options(cmd, o.references_crs, o.strict_crs);
  }
  else
  {
    cmd.add_option("METHOD", o.method_word, "The method, as --method gives it")->type_name("paper|exact|full|track|self");
  }
  cmd.add_option("--method", o.method,
       "paper: the paper's eq. 38 (heading, pitch); exact: closed form per sighting, averaged (heading, pitch, "
       "scale); full: weighted Gauss-Newton with blunder detection (default); track: a heading and pitch bias "
       "drifting over the session, followed over the sightings in time order, each shot corrected at its time; self: "
       "without known points, from the static targets shot from two or more stations (a project file)")
    ->type_name("paper|exact|full|track|self");
  cmd.add_option("--estimate", o.estimate,
       "Unknowns beyond heading and pitch, with --method full (self: scale; offset only with reference points; "
       "offset-up: each station's own height): scale, offset (east, north), offset-up")
    ->type_name("LIST");
  cmd.add_flag("--per-station", o.per_station,
    "Also calibrate each observer set-up (station) from its own reference sightings alone, where they determine the "
    "unknowns: its shots are corrected by its own calibration, the other set-ups' by the session's (paper, exact, "
    "full)");
  cmd.add_option("--exclude", o.exclude,
       "Leave out the reference sightings of these lines of their source (as the messages name them), e.g. 12,40")
    ->type_name("LINE,...");
  cmd.add_flag("--json", o.json,
    "Print one JSON object: method, heading_bias_deg, pitch_bias_deg, range_scale, observer_offset_enu_m, "
    "residual_rms_m, and the covariance, test and residuals (track: the mean bias, and the epochs in 'track')");
  add_sensor_options(cmd, o.sensor);
}

CalibrationMethod calibration_method(const CalibrateOptions& o)
{
  const std::string method = positional_or_option(o.method_word, o.method, "--method");
  try
  {
    return parse_calibration_method(method.empty() ? "full" : method, "--method");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

Unknowns calibration_unknowns(const CalibrateOptions& o)
{
  try
  {
    return Unknowns::parse(o.estimate, "--estimate");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

std::vector<std::size_t> excluded_lines(const CalibrateOptions& o)
{
  std::vector<std::size_t> lines;
  std::string_view rest = o.exclude;
  while (!rest.empty())
  {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    std::size_t line = 0;
    const auto [p, e] = std::from_chars(item.data(), item.data() + item.size(), line);
    if (e != std::errc{} || p != item.data() + item.size() || line == 0)
    {
      throw UsageError(fmt::format("--exclude: {} is not a line number (expected LINE,... of reference sightings, "
                                   "numbers > 0)",
        quoted_value(item)));
    }
    lines.push_back(line);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
  }
  return lines;
}

std::vector<Sighting> without_lines(
  std::vector<Sighting> sightings, std::span<const std::size_t> lines, const std::string& where)
{
  for (const std::size_t line : lines)
  {
    const auto is_it = [line](const Sighting& s) { return s.kind == SightingKind::reference && s.line == line; };
    if (std::ranges::none_of(sightings, is_it))
    {
      throw UsageError(fmt::format("--exclude: line {} is not a reference sighting of {} (expected the line of one)",
        line, where));
    }
    std::erase_if(sightings, is_it);
  }
  return sightings;
}

void check_reference_ranges(std::span<const ReferenceSighting> pairs, const std::string& where)
{
  for (const ReferenceSighting& p : pairs)
  {
    const double distance = LocalFrame(p.observation.observer).enu(p.reference).norm();
    const double off = std::abs(p.observation.range - distance);
    // A point at the observer itself is calibrate's to refuse, with its own words.
    if (distance >= 1e-3 && off > kGrossRangeMetres && off > kGrossRangeFraction * distance)
    {
      throw Error(fmt::format("{}{}: the sighting of reference point {} measured a range of {:.3f} m where the point "
                              "is {:.3f} m from the observer: a gross range error (expected within {:g} % or {:g} m; "
                              "leave it out with --exclude {})",
        where, p.line ? fmt::format(", line {}", p.line) : std::string(), quoted_value(p.name), p.observation.range,
        distance, 100 * kGrossRangeFraction, kGrossRangeMetres, p.line ? std::to_string(p.line) : "LINE"));
    }
  }
}

void run_calibrate(storage::Project& project, const std::string& session, const CalibrateOptions& o)
{
  const CalibrationMethod method = calibration_method(o);
  const Unknowns unknowns = calibration_unknowns(o);
  // The session's own model (imported with it), unless the options give another.
  const std::optional<SensorModel> model =
    given(o.sensor) ? std::optional(sensor_model_from(o.sensor)) : std::nullopt;
  const SessionCalibration c =
    calibrate_session(project, session, method, unknowns, model, excluded_lines(o), o.per_station);
  if (o.json)
  {
    print_json(calibration_json(c, session));
    return;
  }
  print_report(c.result);
  if (c.extra.contains("unobservable"))
  {
    std::cout << fmt::format("\n  {} station(s), {} common target(s); not seen: {}\n", c.extra["stations"].get<std::size_t>(),
      c.extra["common_targets"].get<std::size_t>(), c.extra["unobservable"].get<std::string>());
  }
  if (c.extra.contains("station_calibrations"))
  {
    std::cout << (c.result.method == CalibrationMethod::self
                    ? "\n  per station (one heading, pitch and scale; each station's own height offset, the first's "
                      "the datum):\n"
                    : "\n  per station (each from its own reference sightings; the others keep the session's):\n");
    for (const StationCalibration& sc : c.result.calibration.stations)
    {
      const auto sigma = [&](std::string_view name) {
        const auto it = std::ranges::find(sc.sigmas, name, &std::pair<std::string, double>::first);
        return it == sc.sigmas.end() ? std::string("-") : fmt::format("{:.4f}", it->second);
      };
      std::cout << fmt::format("    station {:>3}: heading {:+.4f} deg (+/- {}), pitch {:+.4f} deg (+/- {}), range x{:.6f}, "
                               "offset {:+.3f} {:+.3f} {:+.3f} m (up +/- {})\n",
        sc.station, sc.heading_bias, sigma("heading_bias_deg"), sc.pitch_bias, sigma("pitch_bias_deg"), sc.range_scale,
        sc.observer_offset_enu.x(), sc.observer_offset_enu.y(), sc.observer_offset_enu.z(), sigma("offset_up_m"));
    }
    for (const auto& n : c.extra.value("stations_not_calibrated", nlohmann::ordered_json::array()))
    {
      std::cout << fmt::format("    station {:>3}: the session's calibration ({} sighting(s): {})\n",
        n["station"].is_null() ? std::string("?") : std::to_string(n["station"].get<std::int64_t>()),
        n["sightings"].get<std::size_t>(), n["reason"].get<std::string>());
    }
  }
  std::cout << fmt::format("\nstored as calibration {} of session '{}' in {}; its targets were recomputed from "
                           "the raw observations\n",
    c.id, session, project.file().string());
}

} // namespace tnav::ops
