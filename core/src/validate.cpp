#include <tnav/core/validate.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>

#include <fmt/format.h>

#include <cstdint>

namespace tnav
{
namespace
{

/// The length of the valid UTF-8 character at the start of `s` and its code point, or 0 when the
/// bytes there are not one (overlong forms, surrogates and values above U+10FFFF are not).
std::size_t utf8_char(std::string_view s, char32_t& code)
{
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char lead = b(0);
  std::size_t n = 0;
  if (lead < 0x80)
  {
    code = lead;
    return 1;
  }
  if (lead >= 0xC2 && lead <= 0xDF)
  {
    n = 2;
    code = lead & 0x1Fu;
  }
  else if (lead >= 0xE0 && lead <= 0xEF)
  {
    n = 3;
    code = lead & 0x0Fu;
  }
  else if (lead >= 0xF0 && lead <= 0xF4)
  {
    n = 4;
    code = lead & 0x07u;
  }
  else
  {
    return 0;
  }
  if (s.size() < n)
  {
    return 0;
  }
  for (std::size_t i = 1; i < n; ++i)
  {
    if ((b(i) & 0xC0u) != 0x80u)
    {
      return 0;
    }
    code = (code << 6) | (b(i) & 0x3Fu);
  }
  static constexpr char32_t smallest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < smallest[n] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
  {
    return 0;
  }
  return n;
}

bool is_control(char32_t c)
{
  return c < 0x20 || (c >= 0x7F && c <= 0x9F);
}

} // namespace

std::string escaped(std::string_view s)
{
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size())
  {
    char32_t code = 0;
    const std::size_t n = utf8_char(s.substr(i), code);
    if (n == 0 || is_control(code))
    {
      // A control character of two bytes (C1) is shown byte by byte too.
      const std::size_t bytes = n == 0 ? 1 : n;
      for (std::size_t k = 0; k < bytes; ++k)
      {
        out += fmt::format("\\x{:02X}", static_cast<unsigned char>(s[i + k]));
      }
      i += bytes;
      continue;
    }
    if (code == '\\')
    {
      out += "\\\\";
    }
    else
    {
      out.append(s.substr(i, n));
    }
    i += n;
  }
  return out;
}

std::string valid_utf8(std::string_view s)
{
  std::string out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size())
  {
    char32_t code = 0;
    const std::size_t n = utf8_char(s.substr(i), code);
    if (n == 0)
    {
      out += "\xEF\xBF\xBD";
      ++i;
      continue;
    }
    out.append(s.substr(i, n));
    i += n;
  }
  return out;
}

std::string quoted_value(std::string_view s)
{
  if (s.size() <= kQuotedLength)
  {
    return "'" + escaped(s) + "'";
  }
  // Cut at a character boundary, so that the cut shows no broken character.
  std::size_t cut = kQuotedLength;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0u) == 0x80u)
  {
    --cut;
  }
  return fmt::format("'{}...' ({} bytes)", escaped(s.substr(0, cut)), s.size());
}

std::optional<std::string> name_problem(std::string_view name)
{
  std::size_t i = 0;
  while (i < name.size())
  {
    char32_t code = 0;
    const std::size_t n = utf8_char(name.substr(i), code);
    if (n == 0)
    {
      return fmt::format("byte {} is not valid UTF-8", i + 1);
    }
    if (code == 0)
    {
      return fmt::format("byte {} is a NUL", i + 1);
    }
    if (is_control(code))
    {
      return fmt::format("byte {} is a control character (U+{:04X})", i + 1, static_cast<std::uint32_t>(code));
    }
    i += n;
  }
  return std::nullopt;
}

void validate_name(std::string_view name, std::string_view field)
{
  if (const auto problem = name_problem(name))
  {
    throw ParseError(fmt::format("{}: {} is not a valid name ({}; expected printable UTF-8 text without control "
                                 "characters)",
      field, quoted_value(name), *problem));
  }
}

void validate_observation(const Observation& o)
{
  check_range(o.time, bounds::kMinTime, bounds::kMaxTime, false, "time",
    "a time from 1900-01-01 to before 2200-01-01, or seconds since 1970 in [-2208988800, 7258118400)");
  check_range(o.observer.lat, -90, 90, true, "lat", "degrees in [-90, 90]");
  check_range(o.observer.lon, -180, 360, false, "lon", "degrees in [-180, 360)");
  check_range(o.observer.h, bounds::kMinHeight, bounds::kMaxHeight, true, "h",
    "a height in metres in [-12000, 100000]");
  check_finite(o.attitude.heading, "heading", "finite degrees");
  check_range(o.attitude.pitch, -90, 90, true, "pitch", "degrees in [-90, 90]");
  check_finite(o.attitude.roll, "roll", "finite degrees");
  check_positive(o.range, "range", "a distance in metres in (0, 1000000]");
  check_range(o.range, 0, bounds::kMaxRange, true, "range", "a distance in metres in (0, 1000000]");
}

void validate_sighting(const Sighting& s)
{
  if (s.name.empty())
  {
    throw ParseError("name: the name is empty (expected the label of the target or reference point)");
  }
  validate_name(s.name, "name");
  if (!s.station.empty())
  {
    validate_name(s.station, "station");
  }
  validate_observation(s.observation);
}

void validate_reference(const ReferencePoint& r)
{
  if (r.name.empty())
  {
    throw ParseError("name: the name is empty (expected the reference point's label)");
  }
  validate_name(r.name, "name");
  check_range(r.position.lat, -90, 90, true, "lat", "degrees in [-90, 90]");
  check_range(r.position.lon, -180, 360, false, "lon", "degrees in [-180, 360)");
  check_range(r.position.h, bounds::kMinHeight, bounds::kMaxHeight, true, "h", "a height in metres in [-12000, 100000]");
  check_positive(r.sigma, "sigma", "metres in (0, 10000]");
  check_range(r.sigma, 0, bounds::kMaxReferenceSigma, true, "sigma", "metres in (0, 10000]");
}

} // namespace tnav
