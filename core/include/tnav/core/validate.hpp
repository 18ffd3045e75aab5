#pragma once
/// @file
/// The one validation of input, at the door: every reader (the observation and reference CSVs, the
/// device stream, the survey shell, `Project::import` for a caller of the library) checks names and
/// measured values with these functions, so the same value is refused everywhere with the same
/// words. The bounds are stated in docs/user-guide.md ("What tnav accepts").
///
/// Also how a value from outside is shown: in a message (`quoted`: escaped and cut) and on a
/// terminal (`escaped`).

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

/// `'s'` escaped as `escaped` does, cut after kQuotedLength bytes of `s` (then "..." and the
/// length): a value from outside as a message quotes it.
[[nodiscard]] std::string quoted(std::string_view s);

/// What is wrong with a name (a target's, reference point's or session's): not valid UTF-8, a NUL
/// byte, a control character (C0, DEL, C1); nothing when it is fine. An empty name is the
/// caller's to judge (a target may be unnamed in a stream, never in a file).
[[nodiscard]] std::optional<std::string> name_problem(std::string_view name);

} // namespace tnav
