// libFuzzer target: the reference point CSV reader. A tnav::Error is the expected answer to bad
// input; anything else is a bug.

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
    (void)tnav::read_references_csv(in, "fuzz.csv");
  }
  catch (const tnav::Error&)
  {
  }
  return 0;
}
