#include "nmea_fields.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace tnav
{

unsigned nmea_checksum(std::string_view body)
{
  unsigned sum = 0;
  for (const char c : body)
  {
    sum ^= static_cast<unsigned char>(c);
  }
  return sum;
}

std::string nmea_sentence(std::string_view body)
{
  return fmt::format("${}*{:02X}", body, nmea_checksum(body));
}

namespace nmea
{
namespace
{

constexpr double kFoot = 0.3048;
constexpr double kYard = 0.9144;

} // namespace

[[noreturn]] void fail(std::string message, NmeaIssueKind kind)
{
  throw FieldError{kind, std::move(message)};
}

std::string_view trim(std::string_view s)
{
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r' || s.front() == '\n'))
  {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n'))
  {
    s.remove_suffix(1);
  }
  return s;
}

/// The quoted value for messages: printable ASCII only, at most 40 characters.
std::string quote(std::string_view s)
{
  std::string out;
  for (const char c : s.substr(0, 40))
  {
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  if (s.size() > 40)
  {
    out += "...";
  }
  return "'" + out + "'";
}

std::vector<std::string_view> split(std::string_view body)
{
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true)
  {
    const std::size_t comma = body.find(',', start);
    if (comma == std::string_view::npos)
    {
      out.push_back(body.substr(start));
      return out;
    }
    out.push_back(body.substr(start, comma - start));
    start = comma + 1;
  }
}

/// A plain decimal number (digits, one point, a leading sign); empty gives NaN.
double number(std::string_view text, std::string_view sentence, std::string_view field)
{
  if (text.empty())
  {
    return kNaN;
  }
  double value = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+' && text.size() > 1 && text[1] != '-')
  {
    ++first;
  }
  const auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::fixed);
  if (ec != std::errc{} || ptr != last || !std::isfinite(value))
  {
    fail(fmt::format("{} {}: {} is not a number", sentence, field, quote(text)));
  }
  return value;
}

double required_number(std::string_view text, std::string_view sentence, std::string_view field)
{
  const double v = number(text, sentence, field);
  if (std::isnan(v))
  {
    fail(fmt::format("{} {}: empty (expected a number)", sentence, field));
  }
  return v;
}

/// `hhmmss[.sss]` as seconds of the day.
double time_of_day(std::string_view text, std::string_view sentence)
{
  const auto digit = [&](std::size_t i) { return text[i] >= '0' && text[i] <= '9' ? text[i] - '0' : -1; };
  bool ok = text.size() >= 6;
  for (std::size_t i = 0; ok && i < 6; ++i)
  {
    ok = digit(i) >= 0;
  }
  double fraction = 0;
  if (ok && text.size() > 6)
  {
    ok = text[6] == '.' && text.size() > 7;
    double scale = 0.1;
    for (std::size_t i = 7; ok && i < text.size(); ++i)
    {
      ok = digit(i) >= 0;
      fraction += digit(i) * scale;
      scale /= 10;
    }
  }
  if (ok)
  {
    const int hh = digit(0) * 10 + digit(1);
    const int mm = digit(2) * 10 + digit(3);
    const int ss = digit(4) * 10 + digit(5);
    if (hh < 24 && mm < 60 && ss <= 60)
    {
      return hh * 3600.0 + mm * 60.0 + ss + fraction;
    }
  }
  fail(fmt::format("{} time: {} is not a time of day (expected hhmmss.ss UTC)", sentence, quote(text)));
}

/// `ddmm.mmmm` / `dddmm.mmmm` and a hemisphere letter, as signed degrees.
double angle_dm(std::string_view value, std::string_view hemisphere, std::string_view sentence, bool latitude)
{
  const std::string_view field = latitude ? "latitude" : "longitude";
  const double v = required_number(value, sentence, field);
  const double degrees = std::floor(v / 100);
  const double minutes = v - degrees * 100;
  const double limit = latitude ? 90 : 180;
  if (v < 0 || minutes >= 60 || degrees + minutes / 60 > limit)
  {
    fail(fmt::format("{} {}: {} is not {} (expected {}mm.mmmm, at most {} degrees)", sentence, field, quote(value),
      latitude ? "a latitude" : "a longitude", latitude ? "dd" : "ddd", limit));
  }
  double deg = degrees + minutes / 60;
  const char positive = latitude ? 'N' : 'E';
  const char negative = latitude ? 'S' : 'W';
  if (hemisphere.size() != 1 || (hemisphere[0] != positive && hemisphere[0] != negative))
  {
    fail(fmt::format("{} {} hemisphere: {} (expected {} or {})", sentence, field, quote(hemisphere), positive, negative));
  }
  return hemisphere[0] == negative ? -deg : deg;
}

double normalize_heading(double deg)
{
  double h = std::fmod(deg, 360.0);
  if (h < 0)
  {
    h += 360;
  }
  return h >= 360 ? 0 : h;
}

double heading_field(std::string_view text, std::string_view sentence, std::string_view field)
{
  const double h = number(text, sentence, field);
  if (!std::isnan(h) && (h < 0 || h > 360))
  {
    fail(fmt::format("{} {}: {} (expected degrees in [0, 360])", sentence, field, quote(text)));
  }
  return std::isnan(h) ? h : normalize_heading(h);
}

double sigma_field(std::string_view text, std::string_view sentence, std::string_view field)
{
  const double s = number(text, sentence, field);
  if (!std::isnan(s) && s < 0)
  {
    fail(fmt::format("{} {}: {} (expected a 1-sigma >= 0)", sentence, field, quote(text)));
  }
  return s;
}

double distance_unit(std::string_view unit, double value, std::string_view field)
{
  if (std::isnan(value))
  {
    return value;
  }
  if (unit == "M")
  {
    return value;
  }
  if (unit == "F")
  {
    return value * kFoot;
  }
  if (unit == "Y")
  {
    return value * kYard;
  }
  fail(fmt::format("PLTIT {} unit: {} (expected F, Y or M)", field, quote(unit)));
}

void degree_unit(std::string_view unit, double value, std::string_view field)
{
  if (!std::isnan(value) && unit != "D")
  {
    fail(fmt::format("PLTIT {} unit: {} (expected D)", field, quote(unit)));
  }
}

} // namespace nmea
} // namespace tnav
