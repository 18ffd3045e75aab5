// gpsd's JSON reports (tnav/core/io/gpsd.hpp): one line, one object, decoded with nlohmann-json
// without exceptions from the parser; the members tnav reads are checked for type and domain.

#include <tnav/core/error.hpp>
#include <tnav/core/io/gpsd.hpp>
#include <tnav/core/time.hpp>
#include <tnav/core/validate.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>

namespace tnav
{
namespace
{

using Json = nlohmann::json;

[[noreturn]] void bad(std::string_view cls, std::string_view member, const Json& value, std::string_view expected)
{
  std::string shown = value.dump(-1, ' ', true, Json::error_handler_t::replace);
  if (shown.size() > 40)
  {
    shown = shown.substr(0, 40) + "...";
  }
  throw ParseError(fmt::format("gpsd {} {}: {} (expected {})", cls, member, shown, expected));
}

/// A number member in [lo, hi], or NaN when absent.
double number(const Json& report, std::string_view cls, const char* member, double lo, double hi,
  std::string_view expected)
{
  const auto it = report.find(member);
  if (it == report.end())
  {
    return GpsdReport::kNone;
  }
  if (!it->is_number())
  {
    bad(cls, member, *it, expected);
  }
  const double v = it->get<double>();
  if (!std::isfinite(v) || v < lo || v > hi)
  {
    bad(cls, member, *it, expected);
  }
  return v;
}

/// An integer member in [lo, hi], or `absent`.
int integer(const Json& report, std::string_view cls, const char* member, int lo, int hi, int absent)
{
  const auto it = report.find(member);
  if (it == report.end())
  {
    return absent;
  }
  if (!it->is_number_integer() || it->get<std::int64_t>() < lo || it->get<std::int64_t>() > hi)
  {
    bad(cls, member, *it, fmt::format("an integer from {} to {}", lo, hi));
  }
  return static_cast<int>(it->get<std::int64_t>());
}

std::optional<double> time_member(const Json& report, std::string_view cls)
{
  const auto it = report.find("time");
  if (it == report.end())
  {
    return std::nullopt;
  }
  if (it->is_string())
  {
    if (const auto t = parse_gpsd_time(it->get_ref<const std::string&>()))
    {
      return t;
    }
  }
  else if (it->is_number() && std::isfinite(it->get<double>()) && it->get<double>() >= 0 && it->get<double>() < 1e11)
  {
    return it->get<double>(); // gpsd before protocol 3.9 gave seconds since 1970
  }
  bad(cls, "time", *it, "an ISO 8601 UTC time, e.g. \"2026-12-14T10:00:00.000Z\"");
}

constexpr double kHeightLimit = 1e6; // metres: far outside any survey, inside what a double shows exactly

} // namespace

std::optional<double> parse_gpsd_time(std::string_view s)
{
  // gpsd's form, YYYY-MM-DDTHH:MM:SS[.f...]Z, and nothing looser (no space for the T, no offset);
  // the date and time themselves are read by core's one parser of ISO 8601 (time.hpp).
  if (s.size() < 20 || s.size() > 40 || s[10] != 'T' || s.back() != 'Z' || s.front() == ' ')
  {
    return std::nullopt;
  }
  try
  {
    return parse_time(s, "time");
  }
  catch (const ParseError&)
  {
    return std::nullopt;
  }
}

int gpsd_fix_quality(int mode, int status)
{
  if (mode < 2)
  {
    return 0;
  }
  switch (status)
  {
  case 2:
    return 2;
  case 3:
    return 4;
  case 4:
    return 5;
  case 5:
  case 6:
    return 6;
  case 7:
    return 7;
  case 8:
    return 8;
  case 9:
    return 3;
  default:
    return 1;
  }
}

GpsdReport decode_gpsd_report(std::string_view line)
{
  if (line.size() > kMaxGpsdReport)
  {
    throw ParseError(
      fmt::format("gpsd report of {} bytes (expected at most {}): skipped", line.size(), kMaxGpsdReport));
  }
  const Json report = Json::parse(line.begin(), line.end(), nullptr, false);
  if (report.is_discarded())
  {
    throw ParseError(fmt::format("gpsd report is not JSON: {}", quoted_value(line.substr(0, 60))));
  }
  if (!report.is_object())
  {
    throw ParseError("gpsd report is not a JSON object (expected {\"class\":...})");
  }
  const auto cls = report.find("class");
  if (cls == report.end() || !cls->is_string())
  {
    throw ParseError("gpsd report has no \"class\" string (expected e.g. \"class\":\"TPV\")");
  }
  GpsdReport r;
  r.class_name = cls->get<std::string>();
  if (r.class_name.size() > 16)
  {
    r.class_name = r.class_name.substr(0, 16);
  }
  const std::string_view name = r.class_name;
  if (name == "TPV")
  {
    r.kind = GpsdReport::Kind::tpv;
    r.time = time_member(report, name);
    r.mode = integer(report, name, "mode", 0, 3, 0);
    r.status = integer(report, name, "status", 0, 99, -1);
    r.lat = number(report, name, "lat", -90, 90, "degrees in [-90, 90]");
    r.lon = number(report, name, "lon", -180, 180, "degrees in [-180, 180]");
    r.alt_hae = number(report, name, "altHAE", -kHeightLimit, kHeightLimit, "metres");
    r.alt_msl = number(report, name, "altMSL", -kHeightLimit, kHeightLimit, "metres");
    if (std::isnan(r.alt_msl))
    {
      r.alt_msl = number(report, name, "alt", -kHeightLimit, kHeightLimit, "metres");
    }
    r.geoid_sep = number(report, name, "geoidSep", -1000, 1000, "metres");
  }
  else if (name == "ATT")
  {
    r.kind = GpsdReport::Kind::att;
    r.time = time_member(report, name);
    r.heading = number(report, name, "heading", 0, 360, "degrees in [0, 360]");
    r.pitch = number(report, name, "pitch", -90, 90, "degrees in [-90, 90]");
    r.roll = number(report, name, "roll", -180, 180, "degrees in [-180, 180]");
  }
  else if (name == "SKY")
  {
    r.kind = GpsdReport::Kind::sky;
    r.time = time_member(report, name);
    r.satellites_used = integer(report, name, "uSat", 0, 1000, -1);
    if (r.satellites_used < 0)
    {
      if (const auto sats = report.find("satellites"); sats != report.end())
      {
        if (!sats->is_array())
        {
          bad(name, "satellites", *sats, "an array of satellite objects");
        }
        int used = 0;
        for (const Json& s : *sats)
        {
          if (!s.is_object())
          {
            bad(name, "satellites", s, "satellite objects");
          }
          const auto u = s.find("used");
          if (u != s.end() && !u->is_boolean())
          {
            bad(name, "satellites used", *u, "true or false");
          }
          used += u != s.end() && u->get<bool>() ? 1 : 0;
        }
        r.satellites_used = used;
      }
    }
    r.hdop = number(report, name, "hdop", 0, 1e4, "a dilution of precision >= 0");
  }
  else if (name == "GST")
  {
    r.kind = GpsdReport::Kind::gst;
    r.time = time_member(report, name);
    r.sigma_lat = number(report, name, "lat", 0, 1e6, "a 1-sigma in metres >= 0");
    r.sigma_lon = number(report, name, "lon", 0, 1e6, "a 1-sigma in metres >= 0");
    r.sigma_alt = number(report, name, "alt", 0, 1e6, "a 1-sigma in metres >= 0");
  }
  return r;
}

} // namespace tnav
