#pragma once
/// @file
/// Strict parsers of the textual values tnav reads from the command line and from files. Each
/// throws ParseError whose message names `field`, quotes the value and says what was expected.

#include <tnav/core/types.hpp>

#include <string_view>

namespace tnav
{

/// `s` without leading and trailing spaces, tabs, CR and LF.
[[nodiscard]] std::string_view trim(std::string_view s);

/// A finite decimal number (leading/trailing spaces allowed, nothing else).
[[nodiscard]] double parse_number(std::string_view text, std::string_view field);

/// `LAT,LON,H` (degrees, degrees, metres): latitude in [-90, 90], longitude in [-180, 360),
/// height finite.
[[nodiscard]] Geodetic parse_geodetic(std::string_view text, std::string_view field);

/// Checks one already-parsed value against a closed/half-open interval; `what` describes the
/// expectation for the message ("degrees in [-90, 90]").
void check_range(double value, double low, double high, bool high_inclusive, std::string_view field,
  std::string_view what);
/// Checks that a value is finite.
void check_finite(double value, std::string_view field, std::string_view what);
/// Checks that a value is finite and > 0.
void check_positive(double value, std::string_view field, std::string_view what);

} // namespace tnav
