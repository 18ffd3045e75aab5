#include <tnav/ops/command.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>

namespace tnav::ops
{

void add_project_arguments(CLI::App& cmd, std::string& file, std::string& session, Front front,
  const std::string& what, const std::string& session_what)
{
  if (front == Front::shell)
  {
    return;
  }
  cmd.add_option("FILE", file, what)->required();
  cmd.add_option("--session", session, session_what)->type_name("S");
}

std::string positional_or_option(const std::string& positional, const std::string& option_value, std::string_view option)
{
  if (!positional.empty() && !option_value.empty())
  {
    throw UsageError(fmt::format("{} is given twice, as '{}' and as {} {} (expected one of them)", option, positional,
      option, option_value));
  }
  return positional.empty() ? option_value : positional;
}

} // namespace tnav::ops
