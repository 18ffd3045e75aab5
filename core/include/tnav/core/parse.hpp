#pragma once
/// @file
/// Strict parsers of the textual values tnav reads from the command line and from files. Each
/// throws ParseError whose message names `field`, quotes the value and says what was expected.

#include <tnav/core/types.hpp>

#include <string_view>
#include <utility>

namespace tnav
{

/// `s` without leading and trailing spaces, tabs, CR and LF.
[[nodiscard]] std::string_view trim(std::string_view s);

/// A finite decimal number (leading/trailing spaces allowed, nothing else).
[[nodiscard]] double parse_number(std::string_view text, std::string_view field);

/// `LAT,LON,H`: latitude in [-90, 90], longitude in [-180, 360), height finite. LAT and LON are
/// decimal degrees or any form parse_latitude / parse_longitude take (`45°30'12.5"N`,
/// `45:30:12.5N`, `45.5N`), H any form parse_length takes (`656ft`, metres when bare).
[[nodiscard]] Geodetic parse_geodetic(std::string_view text, std::string_view field);

/// Units of length tnav reads and prints: the metre, the international foot (0.3048 m) and the
/// US survey foot (1200/3937 m).
enum class LengthUnit
{
  metre,
  foot,
  us_survey_foot,
};
/// Units of angle for bearings and elevations: degrees, or mils of 6400 to the circle (the NATO
/// mil of range finders and artillery: 1 mil = 0.05625 deg).
enum class AngleUnit
{
  degree,
  mil,
};
inline constexpr double kFootMetres = 0.3048;
inline constexpr double kUsSurveyFootMetres = 1200.0 / 3937.0;
inline constexpr double kMilDegrees = 360.0 / 6400.0;

/// Metres in one `unit`.
[[nodiscard]] double metres_per(LengthUnit unit);
/// "m", "ft", "usft".
[[nodiscard]] std::string_view symbol(LengthUnit unit);
/// "deg", "mil".
[[nodiscard]] std::string_view symbol(AngleUnit unit);
/// "m", "ft" or "usft"; anything else a ParseError naming `field`.
[[nodiscard]] LengthUnit parse_length_unit(std::string_view text, std::string_view field);
/// "deg" or "mil"; anything else a ParseError naming `field`.
[[nodiscard]] AngleUnit parse_angle_unit(std::string_view text, std::string_view field);

/// A length in metres from a number with an optional unit: `1000`, `1000m`, `3280ft`,
/// `3280.8usft` (a space may separate the number and the unit). A bare number is metres.
[[nodiscard]] double parse_length(std::string_view text, std::string_view field);
/// An angle in degrees (a bearing, an elevation): a decimal number of degrees, degrees, minutes
/// and seconds as GeographicLib's DMS reader takes them (`30°15'10"`, `30:15:10`, `30d15'`), or
/// mils (`533.3mil`). A hemisphere (N, S, E, W) is refused: it belongs to a latitude or a
/// longitude. A bare number is degrees.
[[nodiscard]] double parse_angle(std::string_view text, std::string_view field);
/// A latitude in degrees: decimal degrees, or DMS with an optional hemisphere N or S
/// (`45°30'12.5"N`, `45:30:12.5N`, `45.5N`, `S33:52`), read by GeographicLib's DMS reader. A
/// hemisphere E or W is refused (a longitude given as a latitude), as are minutes or seconds not in
/// [0, 60) and a latitude outside [-90, 90].
[[nodiscard]] double parse_latitude(std::string_view text, std::string_view field);
/// A longitude in degrees, as parse_latitude with the hemispheres E and W; in [-180, 360).
[[nodiscard]] double parse_longitude(std::string_view text, std::string_view field);

/// Checks one already-parsed value against a closed/half-open interval; `what` describes the
/// expectation for the message ("degrees in [-90, 90]").
void check_range(double value, double low, double high, bool high_inclusive, std::string_view field,
  std::string_view what);
/// Checks that a value is finite.
void check_finite(double value, std::string_view field, std::string_view what);
/// Checks that a value is finite and > 0.
void check_positive(double value, std::string_view field, std::string_view what);

} // namespace tnav
