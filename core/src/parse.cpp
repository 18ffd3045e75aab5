#include <tnav/core/parse.hpp>

#include <tnav/core/error.hpp>

#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <GeographicLib/DMS.hpp>

#include <array>
#include <charconv>
#include <cctype>
#include <cmath>
#include <optional>
#include <utility>

namespace tnav
{
std::string_view trim(std::string_view s)
{
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos)
  {
    return {};
  }
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

double parse_number(std::string_view text, std::string_view field)
{
  std::string_view s = trim(text);
  if (!s.empty() && s.front() == '+')
  {
    s.remove_prefix(1);
  }
  double value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(value))
  {
    throw ParseError(fmt::format("{}: {} is not a number (expected a finite decimal number)", field, quoted_value(text)));
  }
  return value;
}

void check_range(double value, double low, double high, bool high_inclusive, std::string_view field,
  std::string_view what)
{
  const bool ok = std::isfinite(value) && value >= low && (high_inclusive ? value <= high : value < high);
  if (!ok)
  {
    throw ParseError(fmt::format("{}: '{}' is out of range (expected {})", field, value, what));
  }
}

void check_finite(double value, std::string_view field, std::string_view what)
{
  if (!std::isfinite(value))
  {
    throw ParseError(fmt::format("{}: '{}' is not valid (expected {})", field, value, what));
  }
}

void check_positive(double value, std::string_view field, std::string_view what)
{
  if (!(std::isfinite(value) && value > 0))
  {
    throw ParseError(fmt::format("{}: '{}' is out of range (expected {})", field, value, what));
  }
}

namespace
{

/// A plain decimal number, or nothing.
std::optional<double> plain_number(std::string_view text)
{
  try
  {
    return parse_number(text, "");
  }
  catch (const ParseError&)
  {
    return std::nullopt;
  }
}

/// `text` without the unit `suffix` at its end (and the spaces before it), or nothing.
std::optional<std::string_view> without_suffix(std::string_view text, std::string_view suffix)
{
  const std::string_view s = trim(text);
  if (s.size() <= suffix.size() || s.substr(s.size() - suffix.size()) != suffix)
  {
    return std::nullopt;
  }
  return trim(s.substr(0, s.size() - suffix.size()));
}

/// GeographicLib's message with its first letter lower-cased, to follow a colon.
std::string lower_first(std::string message)
{
  if (!message.empty() && message[0] >= 'A' && message[0] <= 'Z')
  {
    message[0] = static_cast<char>(message[0] - 'A' + 'a');
  }
  return message;
}

enum class Hemisphere
{
  none,
  latitude,
  longitude,
};

/// Degrees and the hemisphere's kind through GeographicLib's DMS reader; a ParseError saying what
/// the reader found wrong.
std::pair<double, Hemisphere> decode_dms(std::string_view text, std::string_view field, std::string_view what,
  std::string_view expected)
{
  if (const std::optional<double> v = plain_number(text))
  {
    return {*v, Hemisphere::none};
  }
  const std::string s(trim(text));
  try
  {
    GeographicLib::DMS::flag ind = GeographicLib::DMS::NONE;
    const double v = GeographicLib::DMS::Decode(s, ind);
    if (!std::isfinite(v))
    {
      throw ParseError("not finite");
    }
    const Hemisphere h = ind == GeographicLib::DMS::LATITUDE ? Hemisphere::latitude
                         : ind == GeographicLib::DMS::LONGITUDE ? Hemisphere::longitude
                                                                 : Hemisphere::none;
    return {v, h};
  }
  catch (const std::exception& e)
  {
    throw ParseError(
      fmt::format("{}: {} {} is not a number or an angle: {} (expected {})", field, what, quoted_value(text), lower_first(e.what()), expected));
  }
}

constexpr std::string_view kLatitudeForms = "decimal degrees in [-90, 90], or degrees, minutes, seconds with N or S: "
                                            "45.5, 45.5N, 45:30:12.5N, 45°30'12.5\"N";
constexpr std::string_view kLongitudeForms = "decimal degrees in [-180, 360), or degrees, minutes, seconds with E or W: "
                                             "126.25, 126.25E, 126:15:00E, 126°15'E";

double parse_coordinate(std::string_view text, std::string_view field, bool latitude)
{
  const std::string_view what = latitude ? "latitude" : "longitude";
  const std::string_view forms = latitude ? kLatitudeForms : kLongitudeForms;
  const auto [value, hemisphere] = decode_dms(text, field, what, forms);
  if (hemisphere == (latitude ? Hemisphere::longitude : Hemisphere::latitude))
  {
    throw ParseError(fmt::format("{}: {} {} has the hemisphere of a {} ({}; expected {}: latitude first, then longitude)",
      field, what, quoted_value(text), latitude ? "longitude" : "latitude", latitude ? "E or W" : "N or S", forms));
  }
  const bool ok = latitude ? value >= -90 && value <= 90 : value >= -180 && value < 360;
  if (!ok)
  {
    throw ParseError(fmt::format("{}: {} {} is out of range (expected degrees in {})", field, what,
      quoted_value(text), latitude ? "[-90, 90]" : "[-180, 360)"));
  }
  return value;
}

} // namespace

double metres_per(LengthUnit unit)
{
  switch (unit)
  {
  case LengthUnit::foot:
    return kFootMetres;
  case LengthUnit::us_survey_foot:
    return kUsSurveyFootMetres;
  case LengthUnit::metre:
    break;
  }
  return 1.0;
}

std::string_view symbol(LengthUnit unit)
{
  switch (unit)
  {
  case LengthUnit::foot:
    return "ft";
  case LengthUnit::us_survey_foot:
    return "usft";
  case LengthUnit::metre:
    break;
  }
  return "m";
}

std::string_view symbol(AngleUnit unit)
{
  return unit == AngleUnit::mil ? "mil" : "deg";
}

LengthUnit parse_length_unit(std::string_view text, std::string_view field)
{
  const std::string_view s = trim(text);
  if (s == "m")
  {
    return LengthUnit::metre;
  }
  if (s == "ft")
  {
    return LengthUnit::foot;
  }
  if (s == "usft")
  {
    return LengthUnit::us_survey_foot;
  }
  throw ParseError(fmt::format("{}: {} is not a unit of length (expected m, ft (0.3048 m) or usft (US survey foot, "
                               "1200/3937 m))",
    field, quoted_value(text)));
}

AngleUnit parse_angle_unit(std::string_view text, std::string_view field)
{
  const std::string_view s = trim(text);
  if (s == "deg")
  {
    return AngleUnit::degree;
  }
  if (s == "mil")
  {
    return AngleUnit::mil;
  }
  throw ParseError(
    fmt::format("{}: {} is not a unit of angle (expected deg or mil (6400 to the circle))", field, quoted_value(text)));
}

double parse_length(std::string_view text, std::string_view field)
{
  static constexpr std::array<std::pair<std::string_view, LengthUnit>, 3> units{
    {{"usft", LengthUnit::us_survey_foot}, {"ft", LengthUnit::foot}, {"m", LengthUnit::metre}}};
  std::string_view number = text;
  double scale = 1.0;
  for (const auto& [suffix, unit] : units)
  {
    if (const auto n = without_suffix(text, suffix))
    {
      number = *n;
      scale = metres_per(unit);
      break;
    }
  }
  const std::optional<double> v = plain_number(number);
  if (!v)
  {
    throw ParseError(fmt::format("{}: {} is not a number or a length (expected a number of metres, or with a unit: 1000m, 3280ft, "
                                 "3280usft)",
      field, quoted_value(text)));
  }
  return *v * scale;
}

double parse_angle(std::string_view text, std::string_view field)
{
  constexpr std::string_view forms = "degrees (30.5, 30°30', 30:30:00) or mils of 6400 to the circle (542.2mil)";
  if (const auto n = without_suffix(text, "mil"))
  {
    const std::optional<double> v = plain_number(*n);
    if (!v)
    {
      throw ParseError(fmt::format("{}: {} is not a number or an angle (expected {})", field, quoted_value(text), forms));
    }
    return *v * kMilDegrees;
  }
  if (const auto n = without_suffix(text, "deg"))
  {
    if (const std::optional<double> v = plain_number(*n))
    {
      return *v;
    }
  }
  const auto [value, hemisphere] = decode_dms(text, field, "angle", forms);
  if (hemisphere != Hemisphere::none)
  {
    throw ParseError(fmt::format("{}: angle {} has a hemisphere, which only a latitude or a longitude has (expected {})",
      field, quoted_value(text), forms));
  }
  return value;
}

double parse_latitude(std::string_view text, std::string_view field)
{
  return parse_coordinate(text, field, true);
}

double parse_longitude(std::string_view text, std::string_view field)
{
  return parse_coordinate(text, field, false);
}

Geodetic parse_geodetic(std::string_view text, std::string_view field)
{
  std::array<std::string_view, 3> items{};
  std::string_view rest = text;
  for (std::size_t i = 0; i < 3; ++i)
  {
    const auto comma = rest.find(',');
    const bool last = i == 2;
    if (last != (comma == std::string_view::npos))
    {
      throw ParseError(fmt::format(
        "{}: {} is not a position (expected LAT,LON,H: degrees, degrees, metres)", field, quoted_value(text)));
    }
    items[i] = last ? rest : rest.substr(0, comma);
    rest = last ? std::string_view{} : rest.substr(comma + 1);
  }
  // Decimal numbers keep the messages they always had; the other forms are the parsers' own.
  static constexpr std::array<std::string_view, 3> parts{"latitude", "longitude", "height"};
  std::array<double, 3> values{};
  for (std::size_t i = 0; i < 3; ++i)
  {
    if (const std::optional<double> v = plain_number(items[i]))
    {
      values[i] = *v;
      continue;
    }
    const std::string_view item = trim(items[i]);
    const bool numeric_start = !item.empty() && (std::isdigit(static_cast<unsigned char>(item[0])) != 0 ||
                                                  item[0] == '-' || item[0] == '+' || item[0] == '.' ||
                                                  std::string_view("NSEWnsew").find(item[0]) != std::string_view::npos);
    if (!numeric_start)
    {
      throw ParseError(fmt::format("{}: '{}' has {} '{}', which is not a number (expected LAT,LON,H: "
                                   "degrees, degrees, metres)",
        field, text, parts[i], item));
    }
    values[i] = i == 0 ? parse_latitude(item, field) : i == 1 ? parse_longitude(item, field) : parse_length(item, field);
  }
  const Geodetic g{values[0], values[1], values[2]};
  if (!(g.lat >= -90 && g.lat <= 90))
  {
    throw ParseError(fmt::format(
      "{}: latitude {} in '{}' is out of range (expected degrees in [-90, 90])", field, g.lat, text));
  }
  if (!(g.lon >= -180 && g.lon < 360))
  {
    throw ParseError(fmt::format(
      "{}: longitude {} in '{}' is out of range (expected degrees in [-180, 360))", field, g.lon, text));
  }
  return g;
}

} // namespace tnav
