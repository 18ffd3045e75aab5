#include <tnav/core/command_line.hpp>

#include <tnav/core/error.hpp>

namespace tnav
{

std::vector<std::string> split_command_words(std::string_view line)
{
  std::vector<std::string> out;
  std::string word;
  bool quoted = false;
  bool any = false;
  for (const char c : line)
  {
    if (c == '"')
    {
      quoted = !quoted;
      any = true;
    }
    else if (!quoted && (c == ' ' || c == '\t'))
    {
      if (any)
      {
        out.push_back(word);
      }
      word.clear();
      any = false;
    }
    else if (!quoted && !any && c == '#')
    {
      break; // a comment: '#' at the start of a word
    }
    else
    {
      word += c;
      any = true;
    }
  }
  if (quoted)
  {
    throw UsageError("a quote is not closed (expected \"NAME WITH SPACES\")");
  }
  if (any)
  {
    out.push_back(word);
  }
  return out;
}

} // namespace tnav
