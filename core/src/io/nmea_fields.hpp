#pragma once
// The syntax of NMEA 0183 sentences, for the reader (nmea.cpp): the fields of a sentence, numbers,
// times of day, angles, headings, 1-sigmas and units, and the error a field that cannot be read
// raises. Private to tnav_core; the checksum (nmea_checksum, nmea_sentence) is defined beside
// these, in nmea_fields.cpp.

#include <tnav/core/io/nmea.hpp>

#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace tnav::nmea
{

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A field that cannot be read: the message says which and why; the line becomes an issue.
struct FieldError
{
  NmeaIssueKind kind;
  std::string message;
};

/// Throws FieldError.
[[noreturn]] void fail(std::string message, NmeaIssueKind kind = NmeaIssueKind::malformed);
std::string_view trim(std::string_view s);
/// The quoted value for messages: printable ASCII only, at most 40 characters.
std::string quote(std::string_view s);
/// The comma-separated fields of a sentence body, the address first.
std::vector<std::string_view> split(std::string_view body);
/// A plain decimal number (digits, one point, a leading sign); empty gives NaN.
double number(std::string_view text, std::string_view sentence, std::string_view field);
/// The same; empty is a FieldError.
double required_number(std::string_view text, std::string_view sentence, std::string_view field);
/// `hhmmss[.sss]` as seconds of the day.
double time_of_day(std::string_view text, std::string_view sentence);
/// `ddmm.mmmm` / `dddmm.mmmm` and a hemisphere letter, as signed degrees.
double angle_dm(std::string_view value, std::string_view hemisphere, std::string_view sentence, bool latitude);
/// Degrees in [0, 360).
double normalize_heading(double deg);
/// A heading in [0, 360] degrees, normalized; empty gives NaN.
double heading_field(std::string_view text, std::string_view sentence, std::string_view field);
/// A 1-sigma >= 0; empty gives NaN.
double sigma_field(std::string_view text, std::string_view sentence, std::string_view field);
/// A distance of PLTIT in metres from its unit (F, Y or M); NaN stays NaN.
double distance_unit(std::string_view unit, double value, std::string_view field);
/// Checks that an angle of PLTIT (unless NaN) is in degrees (D).
void degree_unit(std::string_view unit, double value, std::string_view field);

} // namespace tnav::nmea
