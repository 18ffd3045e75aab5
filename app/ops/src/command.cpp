#include <tnav/ops/command.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>

#include <set>

namespace tnav::ops
{
namespace
{

// CLI11's own names for the type of a value, which say less than the positional's name.
bool default_type_name(const std::string& name)
{
  static const std::set<std::string> names{"TEXT", "FLOAT", "INT", "UINT", "BOOLEAN", "NUMBER", "VALUE", "ENUM",
    "CHAR", ""};
  return names.contains(name);
}

std::string positional_word(const CLI::Option& o)
{
  const std::string type = o.get_type_name();
  return default_type_name(type) ? o.get_name(true) : type;
}

std::string option_word(const CLI::Option& o)
{
  std::string name = o.get_name(false, false);
  const std::size_t comma = name.find(',');
  if (comma != std::string::npos)
  {
    name = name.substr(0, comma); // -o,--output: -o
  }
  if (o.get_items_expected_max() == 0)
  {
    return "[" + name + "]";
  }
  return "[" + name + " " + o.get_type_name() + "]";
}

std::string positional_syntax(const std::vector<const CLI::Option*>& positionals)
{
  std::string out;
  std::size_t open = 0;
  for (std::size_t i = 0; i < positionals.size(); ++i)
  {
    const CLI::Option& p = *positionals[i];
    const std::string word = positional_word(p);
    const bool own_brackets = word.find('[') != std::string::npos;
    // A positional that needs the one before it shares its brackets (HEADING PITCH).
    const bool paired = i > 0 && positionals[i - 1]->get_needs().contains(const_cast<CLI::Option*>(&p));
    if (!out.empty())
    {
      out += ' ';
    }
    if (!p.get_required() && !own_brackets && !paired)
    {
      out += '[';
      ++open;
    }
    out += word;
  }
  return out + std::string(open, ']');
}

} // namespace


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

std::string command_syntax(const CLI::App& command, std::size_t width)
{
  std::string head = command.get_name();
  std::vector<const CLI::Option*> positionals = command.get_options([](const CLI::Option* o) { return o->get_positional(); });
  if (!positionals.empty())
  {
    head += " " + positional_syntax(positionals);
  }
  std::string options;
  std::set<std::string> groups;
  for (const CLI::Option* o :
    command.get_options([&](const CLI::Option* o) { return o->nonpositional() && o != command.get_help_ptr(); }))
  {
    if (o->get_group() != "Options")
    {
      if (groups.insert(o->get_group()).second)
      {
        options += fmt::format(" [{} ...]", o->get_name(false, false));
      }
      continue;
    }
    options += " " + option_word(*o);
  }
  if (options.empty())
  {
    return head;
  }
  return head.size() + options.size() <= width ? head + options : head + " [OPTIONS]";
}

} // namespace tnav::ops
