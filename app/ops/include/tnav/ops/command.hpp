#pragma once
/// @file
/// What the definitions of the shared commands (calibrate.hpp, export.hpp, measure.hpp,
/// targets.hpp, snapshot.hpp, edit.hpp) have in common. Each shared command has one CLI11
/// definition, `define_<command>(CLI::App&, <Command>Options&, Front)`, that both front-ends
/// build: `tnav <command>` (which adds the project FILE and `--session`) and the survey shell's
/// command of that name (which supplies both itself), so the two take the same options with the
/// same help text. The front-end sets the callback: it opens the project and chooses the session
/// (project_io.hpp `choose_session`), then runs the operation.

#include <CLI/CLI.hpp>

#include <string>
#include <string_view>

namespace tnav::ops
{

/// The front-end a definition is built for.
enum class Front
{
  subcommand, ///< `tnav <command> FILE [--session S] ...`
  shell,      ///< a line of `tnav survey`: the open project, the survey's session
};

/// Adds the project file and `--session` to a subcommand (nothing for the shell). `what` is the
/// FILE's description; `session` the --session's.
void add_project_arguments(CLI::App& cmd, std::string& file, std::string& session, Front front,
  const std::string& what = "The project file (*.gpkg)",
  const std::string& session_what = "The session (default: the only one)");

/// The value of an option that the shell also takes as a positional argument (its older syntax,
/// e.g. `export geojson OUT` beside `export --format geojson -o OUT`): the one given; a UsageError
/// naming `option` when both are.
[[nodiscard]] std::string positional_or_option(
  const std::string& positional, const std::string& option_value, std::string_view option);

/// The syntax of a command from its CLI11 definition: its name, its positional arguments (optional
/// ones in brackets, nested in order; two that need each other in one pair of brackets; one whose
/// type name holds brackets of its own, such as `[HEADING PITCH] RANGE [NAME]`, as it is) and its
/// options (each `[--flag]` or `[--option VALUE]`, a group of options as its first one and `...`),
/// or `[OPTIONS]` when they would make the line longer than `width`.
[[nodiscard]] std::string command_syntax(const CLI::App& command, std::size_t width = 60);

} // namespace tnav::ops
