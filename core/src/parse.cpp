#include <tnav/core/parse.hpp>

#include <tnav/core/error.hpp>

#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>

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

Geodetic parse_geodetic(std::string_view text, std::string_view field)
{
  std::array<double, 3> values{};
  std::string_view rest = text;
  static constexpr std::array<std::string_view, 3> parts{"latitude", "longitude", "height"};
  for (std::size_t i = 0; i < 3; ++i)
  {
    const auto comma = rest.find(',');
    const bool last = i == 2;
    if (last != (comma == std::string_view::npos))
    {
      throw ParseError(fmt::format(
        "{}: {} is not a position (expected LAT,LON,H: degrees, degrees, metres)", field, quoted_value(text)));
    }
    const std::string_view item = last ? rest : rest.substr(0, comma);
    try
    {
      values[i] = parse_number(item, parts[i]);
    }
    catch (const ParseError&)
    {
      throw ParseError(fmt::format("{}: '{}' has {} '{}', which is not a number (expected LAT,LON,H: "
                                   "degrees, degrees, metres)",
        field, text, parts[i], trim(item)));
    }
    rest = last ? std::string_view{} : rest.substr(comma + 1);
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
