#pragma once
/// @file
/// The one validation of input, at the door: every reader (the observation and reference CSVs, the
/// device stream, the survey shell, `Project::import` for a caller of the library) checks names and
/// measured values with these functions, so the same value is refused everywhere with the same
/// words. The bounds are stated in docs/user-guide.md ("What tnav accepts").
///
/// Also how a value from outside is shown: in a message (`quoted`: escaped and cut) and on a
/// terminal (`escaped`).

#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tnav
{

/// The longest value a message quotes in full (the rest is cut, with "...").
inline constexpr std::size_t kQuotedLength = 40;

/// `s` with every byte that is not printable ASCII or part of a valid UTF-8 character that is
/// printable (not a C0 or C1 control, not DEL) shown as `\xNN`, and a backslash as `\\`: what a
/// name looks like on a terminal, so that no escape sequence reaches it.
[[nodiscard]] std::string escaped(std::string_view s);

/// `s` with each byte that is not part of a valid UTF-8 character replaced by U+FFFD: what a
/// JSON or XML writer puts out for a name stored before names were checked.
[[nodiscard]] std::string valid_utf8(std::string_view s);

/// `'s'` escaped as `escaped` does, cut after kQuotedLength bytes of `s` (then "..." and the
/// length): a value from outside as a message quotes it.
[[nodiscard]] std::string quoted_value(std::string_view s);

/// What is wrong with a name (a target's, reference point's or session's): not valid UTF-8, a NUL
/// byte, a control character (C0, DEL, C1); nothing when it is fine. An empty name is the
/// caller's to judge (a target may be unnamed in a stream, never in a file).
[[nodiscard]] std::optional<std::string> name_problem(std::string_view name);

/// The bounds of what tnav accepts as measured (docs/user-guide.md, "What tnav accepts").
namespace bounds
{
/// A laser range in metres: (0, kMaxRange]. No range finder measures 1000 km; a range beyond it is
/// a broken value, and the positioning of much larger ones overflows.
inline constexpr double kMaxRange = 1e6;
/// An observer's or a reference point's height above the ellipsoid, metres: below the deepest sea
/// floor (-11 km) to the edge of space (100 km).
inline constexpr double kMinHeight = -12000;
inline constexpr double kMaxHeight = 1e5;
/// A time, seconds since 1970-01-01T00:00:00Z: from 1900-01-01 (so that plain seconds since a
/// file's own epoch, small numbers, are times too) to before 2200-01-01.
inline constexpr double kMinTime = -2208988800.0;
inline constexpr double kMaxTime = 7258118400.0;
/// A reference point's 1-sigma per axis, metres: (0, kMaxReferenceSigma]. A point known only to
/// 10 km tells a calibration nothing.
inline constexpr double kMaxReferenceSigma = 1e4;
} // namespace bounds

/// Throws ParseError `FIELD: 'VALUE' is not a valid name (PROBLEM; expected ...)` unless `name`
/// passes `name_problem`. `field` names it in the message (`name`, `--session`).
void validate_name(std::string_view name, std::string_view field);

/// Throws ParseError naming the field (`time`, `lat`, `lon`, `h`, `heading`, `pitch`, `roll`,
/// `range`), its value and the bound, for a value outside `bounds` or not finite.
void validate_observation(const Observation& observation);

/// A sighting: its name (not empty, `validate_name`), its station label when it has one (the same
/// rules) and its observation.
void validate_sighting(const Sighting& sighting);

/// A reference point: its name (not empty), position (`lat`, `lon`, `h` within bounds) and
/// `sigma` in (0, kMaxReferenceSigma].
void validate_reference(const ReferencePoint& reference);

} // namespace tnav
