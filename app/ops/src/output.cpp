#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>

#include <cmath>

#include <algorithm>
#include <iostream>

namespace tnav::ops
{

nlohmann::ordered_json json_array(const Vector3& v)
{
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

void print_json(const nlohmann::ordered_json& j)
{
  // A name that is not UTF-8 (from a file older than the checks at the door) is shown with U+FFFD
  // instead of failing the whole output.
  std::cout << j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << '\n';
}

Table& Table::row(std::string label, std::string value)
{
  rows_.emplace_back(std::move(label), std::move(value));
  return *this;
}

void Table::print() const
{
  std::size_t width = 0;
  for (const auto& [label, value] : rows_)
  {
    width = std::max(width, label.size());
  }
  std::string text = title_ + '\n';
  for (const auto& [label, value] : rows_)
  {
    text += fmt::format("  {:<{}}  {}\n", label, width, value);
  }
  std::cout << text;
}

namespace
{
DisplayUnits g_display_units;

int angle_decimals()
{
  return g_display_units.angle == AngleUnit::mil ? 8 : 10;
}
} // namespace

DisplayUnits display_units()
{
  return g_display_units;
}

void set_display_units(DisplayUnits units)
{
  g_display_units = units;
}

void add_display_options(CLI::App& cmd)
{
  cmd
    .add_option_function<std::string>("--units",
      [](const std::string& v) {
        try
        {
          g_display_units.length = parse_length_unit(v, "--units");
        }
        catch (const ParseError& e)
        {
          throw CLI::ValidationError(e.what());
        }
      },
      "Show lengths in the tables in metres, feet (0.3048 m) or US survey feet (1200/3937 m); JSON and files stay "
      "in metres")
    ->type_name("m|ft|usft");
  cmd
    .add_option_function<std::string>("--angle-units",
      [](const std::string& v) {
        try
        {
          g_display_units.angle = parse_angle_unit(v, "--angle-units");
        }
        catch (const ParseError& e)
        {
          throw CLI::ValidationError(e.what());
        }
      },
      "Show azimuths, elevations, headings and pitches in the tables in degrees or mils (6400 to the circle); "
      "latitudes and longitudes stay in degrees, JSON and files in degrees")
    ->type_name("deg|mil");
}

double length_value(double metres)
{
  return metres / metres_per(g_display_units.length);
}

double angle_value(double degrees)
{
  return g_display_units.angle == AngleUnit::mil ? degrees / kMilDegrees : degrees;
}

std::string degrees(double value)
{
  return fmt::format("{:.10f} deg", value);
}

std::string angle(double degrees)
{
  return fmt::format("{:.{}f} {}", angle_value(degrees), angle_decimals(), symbol(g_display_units.angle));
}

std::string metres(double value)
{
  return fmt::format("{:.6f} {}", length_value(value), symbol(g_display_units.length));
}

std::string metres3(const Vector3& v)
{
  return fmt::format("{:.6f} {:.6f} {:.6f} {}", length_value(v.x()), length_value(v.y()), length_value(v.z()),
    symbol(g_display_units.length));
}

std::string length_plus_minus(double metres, double sigma)
{
  const std::string unit(symbol(g_display_units.length));
  return std::isfinite(sigma)
           ? fmt::format("{:.6f} {} +- {:.6f} (1 sigma)", length_value(metres), unit, length_value(sigma))
           : fmt::format("{:.6f} {}", length_value(metres), unit);
}

std::string angle_plus_minus(double degrees, double sigma)
{
  const std::string unit(symbol(g_display_units.angle));
  const int d = angle_decimals();
  return std::isfinite(sigma)
           ? fmt::format("{:.{}f} {} +- {:.{}f} (1 sigma)", angle_value(degrees), d, unit, angle_value(sigma), d)
           : fmt::format("{:.{}f} {}", angle_value(degrees), d, unit);
}

} // namespace tnav::ops
