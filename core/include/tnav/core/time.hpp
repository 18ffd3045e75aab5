#pragma once
/// @file
/// Times: ISO 8601 UTC date-times to and from seconds since 1970-01-01T00:00:00Z.

#include <string>
#include <string_view>

namespace tnav
{

/// Seconds since 1970-01-01T00:00:00Z of an ISO 8601 date-time (`YYYY-MM-DDTHH:MM:SS[.f...]`
/// followed by `Z`, `+HH:MM`, `-HH:MM` or nothing for UTC), or the value of a plain number of
/// seconds. Throws ParseError naming `field`.
[[nodiscard]] double parse_time(std::string_view text, std::string_view field);

/// `2026-12-14T10:00:00.250Z` (milliseconds) of seconds since 1970-01-01T00:00:00Z.
[[nodiscard]] std::string format_time_iso8601(double seconds);

} // namespace tnav
