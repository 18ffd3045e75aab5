#include <tnav/core/time.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>

#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>

namespace tnav
{
namespace
{

int digits(std::string_view s, std::size_t pos, std::size_t count, bool& ok)
{
  int value = 0;
  for (std::size_t i = pos; i < pos + count; ++i)
  {
    if (i >= s.size() || s[i] < '0' || s[i] > '9')
    {
      ok = false;
      return 0;
    }
    value = value * 10 + (s[i] - '0');
  }
  return value;
}

} // namespace

double parse_time(std::string_view text, std::string_view field)
{
  const std::string_view s = trim(text);
  if (s.size() >= 19 && s[4] == '-' && s[7] == '-' && (s[10] == 'T' || s[10] == ' ') && s[13] == ':' &&
      s[16] == ':')
  {
    bool ok = true;
    const int year = digits(s, 0, 4, ok);
    const int month = digits(s, 5, 2, ok);
    const int day = digits(s, 8, 2, ok);
    const int hour = digits(s, 11, 2, ok);
    const int minute = digits(s, 14, 2, ok);
    const int second = digits(s, 17, 2, ok);
    std::size_t pos = 19;
    double fraction = 0;
    if (ok && pos < s.size() && s[pos] == '.')
    {
      double scale = 0.1;
      ++pos;
      const std::size_t start = pos;
      while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9')
      {
        fraction += (s[pos] - '0') * scale;
        scale /= 10;
        ++pos;
      }
      ok = pos > start;
    }
    int offset_minutes = 0;
    if (ok && pos < s.size())
    {
      if (s[pos] == 'Z' && pos + 1 == s.size())
      {
        ++pos;
      }
      else if ((s[pos] == '+' || s[pos] == '-') && pos + 6 == s.size() && s[pos + 3] == ':')
      {
        const int sign = s[pos] == '+' ? 1 : -1;
        offset_minutes = sign * (60 * digits(s, pos + 1, 2, ok) + digits(s, pos + 4, 2, ok));
        pos += 6;
      }
      else
      {
        ok = false;
      }
    }
    const std::chrono::year_month_day date{
      std::chrono::year{year}, std::chrono::month{static_cast<unsigned>(month)}, std::chrono::day{static_cast<unsigned>(day)}};
    // Second 60 is a leap second; it is counted as the first second of the next minute.
    ok = ok && date.ok() && hour < 24 && minute < 60 && second <= 60;
    if (ok)
    {
      const auto days = std::chrono::sys_days{date}.time_since_epoch().count();
      return static_cast<double>(days) * 86400.0 + hour * 3600.0 + minute * 60.0 + second + fraction -
             offset_minutes * 60.0;
    }
    throw ParseError(fmt::format("{}: {} is not a valid time (expected ISO 8601 UTC such as "
                                 "2026-12-14T10:00:00.250Z, or seconds)",
      field, quoted_value(text)));
  }
  try
  {
    return parse_number(s, field);
  }
  catch (const ParseError&)
  {
    throw ParseError(fmt::format("{}: {} is not a time (expected ISO 8601 UTC such as "
                                 "2026-12-14T10:00:00.250Z, or seconds)",
      field, quoted_value(text)));
  }
}

std::string format_time_iso8601(double seconds)
{
  const double whole_days = std::floor(seconds / 86400.0);
  double rest = seconds - whole_days * 86400.0;
  auto ms = static_cast<long long>(std::llround(rest * 1000.0));
  long long days = static_cast<long long>(whole_days);
  if (ms >= 86400000LL)
  {
    ms -= 86400000LL;
    ++days;
  }
  const std::chrono::year_month_day date{std::chrono::sys_days{std::chrono::days{days}}};
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", static_cast<int>(date.year()),
    static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()), ms / 3600000, ms / 60000 % 60,
    ms / 1000 % 60, ms % 1000);
}

} // namespace tnav
