#pragma once
/// @file
/// The survey shell's words: how one typed line is split before its command parses it.

#include <string>
#include <string_view>
#include <vector>

namespace tnav
{

/// The words of `line`: split at spaces and tabs; a double quote starts or ends a quoted part, in
/// which spaces, tabs and `#` are text (`"pier north"`, `""` is an empty word); a `#` at the start
/// of a word outside quotes starts a comment, to the end of the line, while a `#` inside a word is
/// text (`mast#2`). Throws UsageError when a quote is not closed.
[[nodiscard]] std::vector<std::string> split_command_words(std::string_view line);

} // namespace tnav
