// libFuzzer target: the observation CSV reader. A ParseError is the expected answer to bad input;
// anything else (a crash, a sanitizer report, another exception) is a bug.

#include <tnav/core/error.hpp>
#include <tnav/core/io/csv.hpp>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try
  {
    const auto rows = tnav::read_observations_csv(in, "fuzz.csv");
    // What was read writes back and reads again to as many rows.
    std::ostringstream out;
    tnav::write_observations_csv(out, rows);
    std::istringstream back(out.str());
    if (tnav::read_observations_csv(back, "back.csv").size() != rows.size())
    {
      __builtin_trap();
    }
  }
  catch (const tnav::Error&)
  {
  }
  return 0;
}
