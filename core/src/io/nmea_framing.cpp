// Framing of NMEA sentences in a line: see nmea_framing.hpp and nmea.hpp ("Framing").

#include "nmea_framing.hpp"

#include <tnav/core/io/nmea.hpp>

namespace tnav::nmea
{
namespace
{

bool address_char(char c)
{
  return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
}

/// A character that may be inside a sentence's body: printable ASCII but the delimiters that
/// NMEA 0183 reserves for the start and the checksum of a sentence.
bool body_char(char c)
{
  return c >= 0x20 && c < 0x7f && c != '$' && c != '!' && c != '*';
}

int hex(char c)
{
  if (c >= '0' && c <= '9')
  {
    return c - '0';
  }
  if (c >= 'A' && c <= 'F')
  {
    return c - 'A' + 10;
  }
  if (c >= 'a' && c <= 'f')
  {
    return c - 'a' + 10;
  }
  return -1;
}

bool blank(std::string_view s)
{
  for (const char c : s)
  {
    if (c != ' ' && c != '\t' && c != '\r' && c != '\n')
    {
      return false;
    }
  }
  return true;
}

} // namespace

Framing frame_line(std::string_view line)
{
  Framing out;
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (i < n)
  {
    const std::size_t p = line.find_first_of("$!", i);
    if (p == std::string_view::npos)
    {
      out.noise = out.noise || !blank(line.substr(i));
      break;
    }
    out.noise = out.noise || !blank(line.substr(i, p - i));
    std::size_t lead = p;
    while (lead + 1 < n && line[lead + 1] == '$')
    {
      ++lead; // `$$GNGGA`: a stray `$` is not part of the sentence
    }
    std::size_t a = lead + 1;
    while (a < n && address_char(line[a]))
    {
      ++a;
    }
    if (a - lead - 1 < 2 || a >= n || (line[a] != ',' && line[a] != '*'))
    {
      // Not the start of a sentence: a `$` or `!` inside binary data or text.
      out.noise = true;
      i = lead + 1;
      continue;
    }
    std::size_t e = a;
    while (e < n && body_char(line[e]))
    {
      ++e;
    }
    Piece piece;
    piece.lead = line[lead];
    piece.body = line.substr(lead + 1, e - lead - 1);
    piece.computed = nmea_checksum(piece.body);
    if (e >= n || line[e] != '*')
    {
      piece.kind = Piece::Kind::no_checksum;
      piece.text = line.substr(lead, e - lead);
      out.pieces.push_back(piece);
      i = e;
      continue;
    }
    const int h1 = e + 1 < n ? hex(line[e + 1]) : -1;
    const int h2 = e + 2 < n ? hex(line[e + 2]) : -1;
    if (h1 < 0 || h2 < 0)
    {
      piece.kind = Piece::Kind::bad_digits;
      std::size_t g = e + 1;
      while (g < n && g < e + 3 && line[g] != '$' && line[g] != '!')
      {
        ++g;
      }
      piece.given = line.substr(e + 1, g - e - 1);
      piece.text = line.substr(lead, g - lead);
      out.pieces.push_back(piece);
      i = g;
      continue;
    }
    piece.given = line.substr(e + 1, 2);
    piece.text = line.substr(lead, e + 3 - lead);
    piece.kind = static_cast<unsigned>(h1 * 16 + h2) == piece.computed ? Piece::Kind::sentence : Piece::Kind::mismatch;
    out.pieces.push_back(piece);
    i = e + 3;
  }
  return out;
}

} // namespace tnav::nmea
