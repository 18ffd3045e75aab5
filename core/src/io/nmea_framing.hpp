#pragma once
// The framing of NMEA 0183 sentences in a line (nmea.hpp, "Framing"): where each sentence starts
// and ends, its checksum, and whether the line holds bytes outside any sentence. Private to
// tnav_core; the reader (nmea.cpp) and the format detection use it.

#include <string_view>
#include <vector>

namespace tnav::nmea
{

/// One sentence found in a line, or what is left of one.
struct Piece
{
  enum class Kind
  {
    sentence,      ///< `$BODY*HH` with the right checksum
    no_checksum,   ///< cut before its `*HH` (by the end of the line, another sentence or a binary byte)
    bad_digits,    ///< `*` not followed by two hexadecimal digits
    mismatch,      ///< a checksum that does not match the body
  };
  Kind kind = Kind::sentence;
  char lead = '$';          ///< `$`, or `!` for encapsulated sentences (AIS)
  std::string_view text;    ///< from the lead to the end of the checksum, for messages
  std::string_view body;    ///< between the lead and `*`
  std::string_view given;   ///< the checksum's characters as found
  unsigned computed = 0;    ///< the body's checksum
};

struct Framing
{
  std::vector<Piece> pieces;
  bool noise = false; ///< bytes outside any sentence (binary frames, text)
};

/// The pieces of one line (without its end of line).
Framing frame_line(std::string_view line);

} // namespace tnav::nmea
