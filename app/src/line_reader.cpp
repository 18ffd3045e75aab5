#include "line_reader.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <unistd.h>

// libedit's readline.h uses FILE without including <cstdio> first.
#include <editline/readline.h>

namespace tnav::app
{
namespace
{

constexpr int kHistoryLines = 1000;

} // namespace

std::filesystem::path LineReader::default_history(const std::filesystem::path& project)
{
  if (const char* file = std::getenv("TNAV_HISTORY"); file != nullptr && *file != '\0')
  {
    return file;
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0')
  {
    return std::filesystem::path(home) / ".tnav_history";
  }
  return project.string() + ".history";
}

LineReader::LineReader(std::filesystem::path history)
  : history_(std::move(history))
  , interactive_(::isatty(STDIN_FILENO) == 1)
{
  if (!interactive_)
  {
    return;
  }
  rl_readline_name = "tnav";
  using_history();
  stifle_history(kHistoryLines);
  if (!history_.empty())
  {
    read_history(history_.c_str());
  }
}

LineReader::~LineReader()
{
  if (interactive_ && !history_.empty())
  {
    write_history(history_.c_str());
  }
}

std::optional<std::string> LineReader::read(const std::string& prompt)
{
  if (!interactive_)
  {
    std::string line;
    if (!std::getline(std::cin, line))
    {
      return std::nullopt;
    }
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    return line;
  }
  char* raw = readline(prompt.c_str());
  if (raw == nullptr)
  {
    std::fputs("\n", stdout);
    return std::nullopt;
  }
  std::string line(raw);
  std::free(raw);
  if (line.find_first_not_of(" \t") != std::string::npos)
  {
    add_history(line.c_str());
    if (!history_.empty())
    {
      write_history(history_.c_str());
    }
  }
  return line;
}

} // namespace tnav::app
