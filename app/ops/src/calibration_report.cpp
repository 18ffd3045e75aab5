#include <tnav/ops/calibration_report.hpp>

#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/time.hpp>

#include <fmt/format.h>

#include <iostream>
#include <map>

namespace tnav::ops
{

std::vector<ReferenceSighting> pair_references(
  std::span<const Sighting> sightings, std::span<const ReferencePoint> references, std::string_view source)
{
  std::map<std::string, const ReferencePoint*, std::less<>> by_name;
  for (const ReferencePoint& r : references)
  {
    by_name.emplace(r.name, &r);
  }
  std::vector<ReferenceSighting> out;
  for (const Sighting& s : sightings)
  {
    if (s.kind != SightingKind::reference)
    {
      continue;
    }
    const auto it = by_name.find(s.name);
    if (it == by_name.end())
    {
      throw ParseError(fmt::format("{}:{}: column name: reference point '{}' is not among the known reference "
                                   "points (expected one of the names in the reference file)",
        source, s.line, s.name));
    }
    ReferenceSighting r;
    r.observation = s.observation;
    r.reference = it->second->position;
    r.reference_sigma = it->second->sigma;
    r.name = s.name;
    r.line = s.line;
    out.push_back(std::move(r));
  }
  return out;
}

nlohmann::ordered_json to_json(const CalibrationResult& r)
{
  nlohmann::ordered_json j{
    {"method", std::string(to_string(r.method))},
    {"heading_bias_deg", r.calibration.heading_bias},
    {"pitch_bias_deg", r.calibration.pitch_bias},
    {"range_scale", r.calibration.range_scale},
    {"observer_offset_enu_m", json_array(r.calibration.observer_offset_enu)},
    {"residual_rms_m", r.residual_rms_m},
  };
  nlohmann::ordered_json sigmas = nlohmann::ordered_json::object();
  nlohmann::ordered_json covariance = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < r.parameters.size(); ++i)
  {
    const auto k = static_cast<Eigen::Index>(i);
    sigmas[r.parameters[i]] = std::sqrt(r.covariance(k, k));
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index c = 0; c < r.covariance.cols(); ++c)
    {
      row.push_back(r.covariance(k, c));
    }
    covariance.push_back(row);
  }
  j["parameters"] = r.parameters;
  j["sigma"] = sigmas;
  j["covariance"] = covariance;
  j["degrees_of_freedom"] = r.degrees_of_freedom;
  j["chi_square"] = r.chi_square;
  j["chi_square_limit_99"] = r.chi_square_limit;
  j["variance_factor"] = std::isnan(r.variance_factor) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.variance_factor);
  j["iterations"] = r.iterations;
  j["verdict"] = r.verdict;
  nlohmann::ordered_json residuals = nlohmann::ordered_json::array();
  for (const SightingResidual& s : r.residuals)
  {
    residuals.push_back({{"name", s.name}, {"line", s.line}, {"heading_deg", s.heading_deg}, {"pitch_deg", s.pitch_deg},
      {"range_m", s.range_m}, {"position_enu_m", json_array(s.position_enu)}, {"w", s.w_max}, {"blunder", s.blunder}});
  }
  j["residuals"] = residuals;
  if (!r.calibration.track.empty())
  {
    // The tracked bias, one epoch per reference sighting; storage reads it back from the stored
    // report to correct each shot at its own time.
    nlohmann::ordered_json track = nlohmann::ordered_json::array();
    for (const BiasEstimate& e : r.calibration.track)
    {
      track.push_back({{"time", e.time}, {"time_utc", format_time_iso8601(e.time)},
        {"heading_bias_deg", e.heading_bias_deg}, {"pitch_bias_deg", e.pitch_bias_deg},
        {"heading_sigma_deg", e.heading_sigma_deg}, {"pitch_sigma_deg", e.pitch_sigma_deg}});
    }
    j["track"] = track;
  }
  return j;
}

nlohmann::ordered_json to_json(const StationCalibration& sc)
{
  nlohmann::ordered_json sigmas = nlohmann::ordered_json::object();
  for (const auto& [name, sigma] : sc.sigmas)
  {
    sigmas[name] = sigma;
  }
  return {{"station", sc.station}, {"heading_bias_deg", sc.heading_bias}, {"pitch_bias_deg", sc.pitch_bias},
    {"range_scale", sc.range_scale}, {"observer_offset_enu_m", json_array(sc.observer_offset_enu)}, {"sigmas", sigmas}};
}

void print_report(const CalibrationResult& r)
{
  const auto with_sigma = [&r](double value, std::string_view name, std::string_view unit, int digits) {
    const double s = r.sigma_of(name);
    return std::isnan(s) ? fmt::format("{:.{}f} {} (not estimated)", value, digits, unit)
                         : fmt::format("{:.{}f} +- {:.{}f} {}", value, digits, s, digits, unit);
  };
  const Vector3& o = r.calibration.observer_offset_enu;
  Table summary(fmt::format("calibration ({} method; corrected = measured - bias)", to_string(r.method)));
  summary.row("heading bias", with_sigma(r.calibration.heading_bias, "heading_bias_deg", "deg", 5))
    .row("pitch bias", with_sigma(r.calibration.pitch_bias, "pitch_bias_deg", "deg", 5))
    .row("range scale", with_sigma(r.calibration.range_scale, "range_scale", "(measured / true)", 6))
    .row("observer offset E", with_sigma(o.x(), "offset_east_m", "m", 3))
    .row("observer offset N", with_sigma(o.y(), "offset_north_m", "m", 3))
    .row("observer offset U", with_sigma(o.z(), "offset_up_m", "m", 3));
  // A station's own height offset (calibrate --method self --estimate offset-up): beside the
  // common one (the first station's, or none without a known point).
  for (const StationCalibration& st : r.calibration.stations)
  {
    const std::string name = fmt::format("offset_up_m_station_{}", st.station);
    if (std::ranges::find(r.parameters, name) != r.parameters.end())
    {
      summary.row(fmt::format("  station {} own U", st.station), with_sigma(st.observer_offset_enu.z() - o.z(), name, "m", 3));
    }
  }
  summary.row("residual RMS", metres(r.residual_rms_m))
    .row("test", r.degrees_of_freedom > 0 ? fmt::format("chi-square {:.2f} with {} dof (99 % limit {:.2f}), variance factor {:.3f}",
                                              r.chi_square, r.degrees_of_freedom, r.chi_square_limit, r.variance_factor)
                                          : std::string("no redundancy"))
    .row("verdict", r.verdict)
    .print();
  if (!r.calibration.track.empty())
  {
    std::string table = fmt::format("\n  bias against time (smoothed; a shot takes the bias interpolated at its time)\n"
                                    "  {:<24} {:>9} {:>16} {:>16}\n",
      "time (UTC)", "t s", "heading bias deg", "pitch bias deg");
    const double t0 = r.calibration.track.front().time;
    for (const BiasEstimate& e : r.calibration.track)
    {
      table += fmt::format("  {:<24} {:>9.1f} {:>7.5f} +- {:.5f} {:>7.5f} +- {:.5f}\n", format_time_iso8601(e.time),
        e.time - t0, e.heading_bias_deg, e.heading_sigma_deg, e.pitch_bias_deg, e.pitch_sigma_deg);
    }
    std::cout << table;
  }
  std::string text = fmt::format("\n  {:<16} {:>6} {:>11} {:>11} {:>9} {:>9} {:>7}\n", "sighting", "line", "heading deg",
    "pitch deg", "range m", "|pos| m", "w");
  for (const SightingResidual& s : r.residuals)
  {
    text += fmt::format("  {:<16} {:>6} {:>11.5f} {:>11.5f} {:>9.3f} {:>9.3f} {:>7.2f}{}\n", s.name, s.line, s.heading_deg,
      s.pitch_deg, s.range_m, s.position_enu.norm(), s.w_max, s.blunder ? "  blunder" : "");
  }
  std::cout << text;
}

} // namespace tnav::ops
