// libFuzzer target: the device-stream reader (nmea.hpp) on arbitrary bytes, in one piece and
// line by line through the incremental reader with a tight settling window.

#include <tnav/core/io/nmea.hpp>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  const tnav::NmeaLog log = tnav::read_nmea_log(in, "fuzz");
  // Every counted issue is listed, and no shot is invented.
  const auto& c = log.counts;
  if (log.issues.size() != c.bad_checksum + c.malformed + c.unknown + c.rejected || log.shots.size() != c.shots)
  {
    __builtin_trap();
  }
  tnav::NmeaOptions options;
  options.attitude_source = tnav::AttitudeSource::ins;
  options.max_fix_gap = 0;
  options.max_attitude_gap = 0;
  tnav::NmeaReader reader("fuzz", options);
  std::istringstream again(text);
  std::string line;
  while (std::getline(again, line))
  {
    (void)reader.feed(line);
  }
  (void)reader.finish();
  std::istringstream detect(text);
  (void)tnav::detect_observation_format(detect);
  return 0;
}
