#pragma once
/// @file
/// How the CLI prints: JSON objects with round-trip numbers, and aligned two-column tables.

#include <tnav/core/parse.hpp>
#include <tnav/core/types.hpp>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace tnav::ops
{

/// `[x, y, z]`.
[[nodiscard]] nlohmann::ordered_json json_array(const Vector3& v);

/// Prints `j` on one line on stdout. nlohmann::ordered_json writes doubles with the shortest digits that
/// round-trip.
void print_json(const nlohmann::ordered_json& j);

/// A readable table: a title, then one `label  value` row per fact, labels aligned.
class Table
{
public:
  explicit Table(std::string title) : title_(std::move(title)) {}
  Table& row(std::string label, std::string value);
  /// Prints to stdout.
  void print() const;

private:
  std::string title_;
  std::vector<std::pair<std::string, std::string>> rows_;
};

/// The units the text output shows lengths and angles (bearings, elevations) in: `--units
/// m|ft|usft` and `--angle-units deg|mil`. JSON, CSV and the other files stay in metres and
/// degrees. The one place text is formatted in them: metres(), metres3(), angle(), length_value().
struct DisplayUnits
{
  LengthUnit length = LengthUnit::metre;
  AngleUnit angle = AngleUnit::degree;
};
/// The units now in force (process-wide; the survey shell sets them again before each line).
[[nodiscard]] DisplayUnits display_units();
void set_display_units(DisplayUnits units);
/// Adds `--units m|ft|usft` and `--angle-units deg|mil` to `cmd`; given, they take effect while
/// the command line is parsed (core parse_length_unit, parse_angle_unit).
void add_display_options(CLI::App& cmd);

/// Degrees with 10 decimals (1e-10 deg, about 10 micrometres on the ground): latitudes and
/// longitudes, always degrees.
[[nodiscard]] std::string degrees(double value);
/// A bearing or an elevation in the display unit: degrees with 10 decimals, or mils with 8.
[[nodiscard]] std::string angle(double degrees);
/// A length given in metres, in the display unit with 6 decimals and its symbol ("12.000000 m",
/// "39.370079 ft").
[[nodiscard]] std::string metres(double value);
/// Three length components, `e n u` or `x y z`, in the display unit.
[[nodiscard]] std::string metres3(const Vector3& v);
/// A length given in metres, as a number in the display unit (no symbol).
[[nodiscard]] double length_value(double metres);
/// An angle given in degrees, as a number in the display unit.
[[nodiscard]] double angle_value(double degrees);
/// A value with its 1-sigma, "v unit +- s (1 sigma)", a length (in the display unit, 6 decimals)
/// or an angle (10 decimals of a degree, 8 of a mil).
[[nodiscard]] std::string length_plus_minus(double metres, double sigma);
[[nodiscard]] std::string angle_plus_minus(double degrees, double sigma);

} // namespace tnav::ops
