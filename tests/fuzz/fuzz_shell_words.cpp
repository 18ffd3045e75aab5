// libFuzzer target: the survey shell's line splitter (tnav/core/command_line.hpp) and the one check
// of names with how a value is shown (tnav/core/validate.hpp). A UsageError (an unclosed quote) is
// the expected answer to bad input; a crash, a sanitizer report or a broken invariant is a bug.

#include <tnav/core/command_line.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/validate.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string line(reinterpret_cast<const char*>(data), size);
  // What a message and a terminal show is itself a valid name, whatever the input.
  if (tnav::name_problem(tnav::escaped(line)) || tnav::name_problem(tnav::quoted_value(line)))
  {
    __builtin_trap();
  }
  if (tnav::name_problem(tnav::valid_utf8(line)).value_or("").find("UTF-8") != std::string::npos)
  {
    __builtin_trap();
  }
  try
  {
    const auto words = tnav::split_command_words(line);
    // Each word quoted and joined splits back to the same words.
    std::string again;
    for (const std::string& w : words)
    {
      if (w.find('"') != std::string::npos)
      {
        __builtin_trap(); // quotes delimit, they are never text
      }
      again += "\"" + w + "\" ";
    }
    if (tnav::split_command_words(again) != words)
    {
      __builtin_trap();
    }
  }
  catch (const tnav::UsageError&)
  {
  }
  return 0;
}
