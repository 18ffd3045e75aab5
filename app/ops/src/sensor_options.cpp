#include <tnav/ops/sensor_options.hpp>

#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>

#include <fmt/format.h>

#include <vector>

namespace tnav::ops
{
namespace
{

// Comma-separated numbers given to `option`; exactly `count` of them, or `min_count`..`count`.
std::vector<double> numbers_option(const std::string& value, std::string_view option, std::size_t min_count,
  std::size_t count, std::string_view expected)
{
  std::vector<double> out;
  std::string_view rest = value;
  while (true)
  {
    const auto comma = rest.find(',');
    std::string item(rest.substr(0, comma));
    bool percent = false;
    if (!item.empty() && item.back() == '%')
    {
      percent = true;
      item.pop_back();
    }
    double x = 0;
    try
    {
      x = parse_number(item, option);
    }
    catch (const ParseError&)
    {
      throw UsageError(fmt::format("{}: '{}' is not valid (expected {})", option, value, expected));
    }
    out.push_back(percent ? x / 100 : x);
    if (comma == std::string_view::npos)
    {
      break;
    }
    rest.remove_prefix(comma + 1);
  }
  if (out.size() < min_count || out.size() > count)
  {
    throw UsageError(fmt::format("{}: '{}' is not valid (expected {})", option, value, expected));
  }
  for (const double x : out)
  {
    if (x < 0)
    {
      throw UsageError(fmt::format("{}: '{}' has a negative value (expected 1-sigma values >= 0)", option, value));
    }
  }
  return out;
}

void set_position(const std::string& value, std::string_view option, bool bias, SensorModel& m)
{
  if (value.empty())
  {
    return;
  }
  const auto v = numbers_option(value, option, 3, 3, "E,N,U in metres, 1-sigma");
  (bias ? m.east.bias : m.east.sigma) = v[0];
  (bias ? m.north.bias : m.north.sigma) = v[1];
  (bias ? m.up.bias : m.up.sigma) = v[2];
}

void set_angle(const std::string& value, std::string_view option, double& target)
{
  if (!value.empty())
  {
    target = numbers_option(value, option, 1, 1, "degrees, 1-sigma")[0];
  }
}

void set_range(const std::string& value, std::string_view option, bool bias, RangeError& r)
{
  if (value.empty())
  {
    return;
  }
  const auto v = numbers_option(value, option, 1, 2, "M[,FRACTION]: metres, then a fraction of range such as 0.0015 or 0.15%");
  (bias ? r.constant.bias : r.constant.sigma) = v[0];
  (bias ? r.proportional.bias : r.proportional.sigma) = v.size() > 1 ? v[1] : 0.0;
}

nlohmann::ordered_json source(const ErrorSource& e)
{
  return {{"bias", e.bias}, {"sigma", e.sigma}};
}

} // namespace

bool given(const SensorOptions& o)
{
  return o.base != "paper" || !o.bias_position.empty() || !o.sigma_position.empty() || !o.bias_heading.empty() ||
         !o.sigma_heading.empty() || !o.bias_pitch.empty() || !o.sigma_pitch.empty() || !o.bias_range.empty() ||
         !o.sigma_range.empty();
}

void add_sensor_options(CLI::App& cmd, SensorOptions& o)
{
  const char* group = "Sensor model (1-sigma; bias: systematic over a set-up, sigma: random per shot)";
  cmd.add_option("--sensor", o.base, "Base model: paper (the paper's figures: position 0.2 m E/N, heading 0.2 deg, pitch 0.1 deg, range 0.15 %, all systematic) or zero")
    ->check(CLI::IsMember({"paper", "zero"}))
    ->group(group);
  cmd.add_option("--bias-position", o.bias_position, "Systematic observer position error")->type_name("E,N,U")->group(group);
  cmd.add_option("--sigma-position", o.sigma_position, "Random observer position error")->type_name("E,N,U")->group(group);
  cmd.add_option("--bias-heading", o.bias_heading, "Systematic heading error")->type_name("DEG")->group(group);
  cmd.add_option("--sigma-heading", o.sigma_heading, "Random heading error")->type_name("DEG")->group(group);
  cmd.add_option("--bias-pitch", o.bias_pitch, "Systematic pitch error")->type_name("DEG")->group(group);
  cmd.add_option("--sigma-pitch", o.sigma_pitch, "Random pitch error")->type_name("DEG")->group(group);
  cmd.add_option("--bias-range", o.bias_range, "Systematic range error: constant metres, proportional part")
    ->type_name("M[,FRACTION]")
    ->group(group);
  cmd.add_option("--sigma-range", o.sigma_range, "Random range error: constant metres, proportional part")
    ->type_name("M[,FRACTION]")
    ->group(group);
}

SensorModel sensor_model_from(const SensorOptions& o)
{
  SensorModel m = o.base == "zero" ? SensorModel{} : SensorModel::paper();
  set_position(o.bias_position, "--bias-position", true, m);
  set_position(o.sigma_position, "--sigma-position", false, m);
  set_angle(o.bias_heading, "--bias-heading", m.heading.bias);
  set_angle(o.sigma_heading, "--sigma-heading", m.heading.sigma);
  set_angle(o.bias_pitch, "--bias-pitch", m.pitch.bias);
  set_angle(o.sigma_pitch, "--sigma-pitch", m.pitch.sigma);
  set_range(o.bias_range, "--bias-range", true, m.range);
  set_range(o.sigma_range, "--sigma-range", false, m.range);
  return m;
}

nlohmann::ordered_json to_json(const SensorModel& m)
{
  return {
    {"position_enu_m", {{"bias", {m.east.bias, m.north.bias, m.up.bias}}, {"sigma", {m.east.sigma, m.north.sigma, m.up.sigma}}}},
    {"heading_deg", source(m.heading)},
    {"pitch_deg", source(m.pitch)},
    {"range_constant_m", source(m.range.constant)},
    {"range_proportional", source(m.range.proportional)},
  };
}

nlohmann::ordered_json to_json(const Covariance3& c, const Accuracy& a)
{
  nlohmann::ordered_json cov = nlohmann::ordered_json::array();
  nlohmann::ordered_json axes = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i)
  {
    cov.push_back({c(i, 0), c(i, 1), c(i, 2)});
    axes.push_back(json_array(a.ellipsoid.axes_enu.col(i)));
  }
  return {
    {"covariance_enu_m2", cov},
    {"sigma_enu_m", {std::sqrt(c(0, 0)), std::sqrt(c(1, 1)), std::sqrt(c(2, 2))}},
    {"ellipsoid_1sigma", {{"semi_axes_m", json_array(a.ellipsoid.semi_axes)}, {"axes_enu", axes}}},
    {"cep50_m", a.cep50},
    {"ce90_m", a.ce90},
    {"le90_m", a.le90},
    {"sep50_m", a.sep50},
    {"sep90_m", a.sep90},
  };
}

} // namespace tnav::ops
