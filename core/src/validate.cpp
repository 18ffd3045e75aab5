#include <tnav/core/validate.hpp>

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

std::string quoted(std::string_view s)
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

} // namespace tnav
