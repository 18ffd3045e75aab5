// libFuzzer target: gpsd's JSON reports (gpsd.hpp). Every line of the input is decoded alone, which
// may only throw tnav::ParseError; then the whole input is read as a gpsd:// stream (reports and
// raw sentences interleaved, NmeaOptions::gpsd) in one piece and in chunks, which must agree, and
// every malformed report must be listed with its line.

#include <tnav/core/error.hpp>
#include <tnav/core/io/gpsd.hpp>
#include <tnav/core/io/nmea.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= text.size())
  {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    try
    {
      (void)tnav::decode_gpsd_report(std::string_view(text).substr(start, end - start));
    }
    catch (const tnav::ParseError&)
    {
    }
    start = end + 1;
  }

  tnav::NmeaOptions options;
  options.gpsd = true;
  std::istringstream in(text);
  const tnav::NmeaLog log = tnav::read_nmea_log(in, "fuzz", options);
  const auto& c = log.counts;
  if (log.issues.size() != c.bad_checksum + c.malformed + c.rejected || log.shots.size() != c.shots)
  {
    __builtin_trap();
  }
  tnav::NmeaReader chunked("fuzz", options);
  std::size_t shots = 0;
  unsigned seed = size > 0 ? data[0] : 1;
  for (std::size_t at = 0; at < text.size();)
  {
    seed = seed * 1103515245U + 12345U;
    const std::size_t n = 1 + (seed >> 16) % 16;
    shots += chunked.feed_data(std::string_view(text).substr(at, n)).size();
    at += n;
  }
  shots += chunked.finish().size();
  const auto& k = chunked.counts();
  if (shots != c.shots || k.malformed != c.malformed || k.gpsd_reports != c.gpsd_reports ||
      k.gpsd_carried != c.gpsd_carried || k.gpsd_unused != c.gpsd_unused || k.lines != c.lines)
  {
    __builtin_trap();
  }
  (void)chunked.health();
  return 0;
}
