// libFuzzer target: the device-stream reader (nmea.hpp) on arbitrary bytes: in one piece, line by
// line through the incremental reader with a tight settling window, and through feed_data in
// chunks whose sizes the input chooses, which must read exactly what the one-piece read reads
// (the framing: ends of line LF, CR, CR LF split across chunks, resynchronising at `$` and `!`,
// stray `$`, binary bytes around sentences); and the format detection.

#include <tnav/core/io/nmea.hpp>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>

namespace
{

bool same(const tnav::NmeaCounts& a, const tnav::NmeaCounts& b)
{
  return a.lines == b.lines && a.sentences == b.sentences && a.shots == b.shots && a.bad_checksum == b.bad_checksum &&
         a.malformed == b.malformed && a.unknown == b.unknown && a.rejected == b.rejected && a.noise == b.noise &&
         a.first_noise_line == b.first_noise_line && a.refused_fixes == b.refused_fixes &&
         a.dead_reckoning == b.dead_reckoning && a.geoid_filled == b.geoid_filled && a.unknown_types == b.unknown_types;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  const tnav::NmeaLog log = tnav::read_nmea_log(in, "fuzz");
  // Every counted issue is listed (unknown sentences are counted by type, not listed), and no
  // shot is invented.
  const auto& c = log.counts;
  std::size_t by_type = 0;
  for (const auto& [type, n] : c.unknown_types)
  {
    by_type += n;
  }
  if (log.issues.size() != c.bad_checksum + c.malformed + c.rejected || log.shots.size() != c.shots ||
      by_type != c.unknown || c.noise > c.lines || (c.noise > 0) != (c.first_noise_line > 0))
  {
    __builtin_trap();
  }
  for (const tnav::NmeaIssue& issue : log.issues)
  {
    if (issue.line == 0 || issue.line > c.lines)
    {
      __builtin_trap();
    }
  }

  // In chunks: the first byte seeds their sizes (1 to 16 bytes), so a CR LF, a `$$` or a
  // checksum falls across two of them.
  tnav::NmeaReader chunked("fuzz");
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
  if (!same(chunked.counts(), c) || shots != c.shots || chunked.issues().size() != log.issues.size())
  {
    __builtin_trap();
  }

  // Lines split at LF only (as std::getline gives them): feed splits them at their CRs.
  tnav::NmeaReader by_line("fuzz");
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line))
  {
    (void)by_line.feed(line);
  }
  (void)by_line.finish();
  if (!same(by_line.counts(), c))
  {
    __builtin_trap();
  }

  tnav::NmeaOptions options;
  options.attitude_source = tnav::AttitudeSource::ins;
  options.max_fix_gap = 0;
  options.max_attitude_gap = 0;
  options.refuse_dead_reckoning = true;
  options.date = std::chrono::year_month_day{std::chrono::year{2026}, std::chrono::month{12}, std::chrono::day{14}};
  tnav::NmeaReader reader("fuzz", options);
  std::istringstream again(text);
  while (std::getline(again, line))
  {
    (void)reader.feed(line);
  }
  (void)reader.finish();
  std::istringstream detect(text);
  (void)tnav::detect_observation_format(detect);
  return 0;
}
