#pragma once
/// @file
/// The survey shell's input lines: with line editing and history (Debian's libedit, through its
/// readline-compatible API) when standard input is a terminal, plain lines without prompts
/// otherwise (a pipe, a file), so the shell can be driven by a script.

#include <filesystem>
#include <optional>
#include <string>

namespace tnav::app
{

/// Reads lines from standard input. One per process (libedit's state is global). Not thread-safe:
/// one thread reads.
class LineReader
{
public:
  /// `history`: the history file, read now and written at each line (interactive only); empty:
  /// no history file.
  explicit LineReader(std::filesystem::path history);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line without its end of line, or nothing at the end of the input. `prompt` is shown
  /// on a terminal only.
  [[nodiscard]] std::optional<std::string> read(const std::string& prompt);
  /// Whether standard input is a terminal (line editing and prompts).
  [[nodiscard]] bool interactive() const noexcept { return interactive_; }

  /// The history file: $TNAV_HISTORY if set, else ~/.tnav_history, else beside `project`.
  [[nodiscard]] static std::filesystem::path default_history(const std::filesystem::path& project);

private:
  std::filesystem::path history_;
  bool interactive_ = false;
};

} // namespace tnav::app
