#pragma once
/// @file
/// Device input: a reader of the NMEA 0183 sentences of a GNSS/INS and of a Laser Technology
/// TruPulse range finder, interleaved in one stream (a log file, a FIFO, standard input or a serial
/// line), that turns each laser shot into a tnav::Sighting.
///
/// Sentences read (any talker for the standard ones: `GP`, `GN`, `GL`, `GA`, `GB`, `IN`, `HE`...):
///
/// | sentence | fields used | becomes |
/// |---|---|---|
/// | `GGA` | time, lat, lon, quality, altitude, geoid separation | a fix; ellipsoidal height = altitude (above the geoid) + geoid separation |
/// | `RMC` | time, status, date | the date (NMEA gives only the time of day elsewhere) |
/// | `GST` | time, 1-sigma of latitude, longitude, altitude (metres) | the fix's position 1-sigma |
/// | `HDT` | true heading (degrees) | a heading sample at the stream clock |
/// | `PASHR` | time, true heading, roll, pitch (degrees), their 1-sigma (degrees) | an attitude sample |
/// | `PLTIT,HV` | horizontal distance, azimuth, inclination, slope distance; units F, Y or M | a laser shot |
/// | `PTNAV,TGT` | name, kind (`target` or `reference`) | the name and kind of the following shots |
///
/// Every sentence must carry its checksum (`*HH`, the XOR of the characters between `$` and `*`).
/// A sentence with a bad checksum, a malformed field or an unknown address is counted and reported
/// with its line number, and the reading goes on: nothing in a stream is fatal.
///
/// Time: the stream clock is the time of the latest time-stamped sentence (GGA, RMC, GST, PASHR);
/// HDT, PLTIT and PTNAV carry no time and are stamped with the clock. The date comes from RMC (a
/// shot is rejected until an RMC has given one); a time of day that goes back by more than 12 hours
/// is the next day.
///
/// A shot takes its observer position from the GGA fixes interpolated linearly to the shot's time
/// (between two fixes at most `max_fix_gap` apart, or the nearest fix if it is within
/// `max_fix_age`), its heading and pitch from the laser (the TruPulse's compass and inclinometer)
/// or, when the azimuth is empty or `attitude_source` is `ins`, from the INS samples interpolated
/// the same way (`max_attitude_gap`, `max_attitude_age`), and its range from the slope distance.
/// A shot without a recent enough fix or attitude is rejected with the reason.
///
/// Naming: `$PTNAV,TGT,NAME,KIND*HH` sets the current name and kind; every following shot gets them
/// until the next PTNAV (so repeated shots of one moving target form its track). `KIND` is
/// `target` (or `T`, or empty) or `reference` (or `R`): a reference shot sights a reference point
/// of that name. `$PTNAV,TGT,,*HH` goes back to numbered names: shots with no current name are
/// `T1`, `T2`, ... (the prefix is settable), kind target.

#include <tnav/core/shot_sigma.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tnav
{

/// Where the heading and pitch of a shot come from.
enum class AttitudeSource
{
  laser, ///< the TruPulse's azimuth and inclination; an empty azimuth falls back to the INS heading
  ins,   ///< the INS heading and pitch (PASHR, HDT); the laser gives only the distance
};

struct NmeaOptions
{
  double max_fix_gap = 2.0;       ///< seconds: two fixes at most this far apart are interpolated
  double max_fix_age = 1.0;       ///< seconds: otherwise the nearest fix is used if this close
  double max_attitude_gap = 0.5;  ///< seconds, the same for attitude samples
  double max_attitude_age = 0.25; ///< seconds
  AttitudeSource attitude_source = AttitudeSource::laser;
  std::string default_prefix = "T"; ///< numbered names of unnamed shots: T1, T2, ...
};

/// What went wrong with one line of a stream.
enum class NmeaIssueKind
{
  bad_checksum, ///< no `*HH`, or a checksum that does not match
  malformed,    ///< not a sentence, or a field that is missing or out of its domain
  unknown,      ///< a well-formed sentence tnav does not read (e.g. GSV)
  rejected,     ///< a laser shot without a recent enough fix, attitude or date
};

[[nodiscard]] std::string_view to_string(NmeaIssueKind kind);

struct NmeaIssue
{
  std::size_t line = 0; ///< 1-based
  NmeaIssueKind kind = NmeaIssueKind::malformed;
  std::string message;  ///< `source:line: what, the value, what was expected`
};

/// One accepted shot.
struct NmeaShot
{
  Sighting sighting; ///< time in seconds since 1970-01-01T00:00:00Z; line of the PLTIT sentence
  ShotSigma sigma;
};

/// Counts of one stream.
struct NmeaCounts
{
  std::size_t lines = 0;        ///< lines read, empty ones included
  std::size_t sentences = 0;    ///< sentences read without an issue
  std::size_t shots = 0;        ///< accepted shots
  std::size_t bad_checksum = 0;
  std::size_t malformed = 0;
  std::size_t unknown = 0;
  std::size_t rejected = 0;
};

/// The incremental reader, for live streams: feed it lines as they come, take the shots it gives
/// back. A shot waits until a fix and an attitude sample at or after its time have arrived (so it
/// can be interpolated) or until the clock has moved past it by the largest gap; `finish` settles
/// the waiting ones at the end of the stream. Not thread-safe; one reader per stream.
class NmeaReader
{
public:
  /// `source` names the stream in messages.
  explicit NmeaReader(std::string source, NmeaOptions options = {});
  ~NmeaReader();
  NmeaReader(const NmeaReader&) = delete;
  NmeaReader& operator=(const NmeaReader&) = delete;
  NmeaReader(NmeaReader&&) noexcept;
  NmeaReader& operator=(NmeaReader&&) noexcept;

  /// Reads one line (without its end of line; a trailing CR is ignored). Returns the shots it
  /// settled, oldest first. Never throws for the content of the line.
  std::vector<NmeaShot> feed(std::string_view line);
  /// Settles the shots still waiting, at the end of the stream.
  std::vector<NmeaShot> finish();

  [[nodiscard]] const NmeaCounts& counts() const noexcept;
  [[nodiscard]] const std::vector<NmeaIssue>& issues() const noexcept;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A whole stream read to its end.
struct NmeaLog
{
  std::vector<NmeaShot> shots;
  std::vector<NmeaIssue> issues;
  NmeaCounts counts;

  /// The sightings of the shots, in order.
  [[nodiscard]] std::vector<Sighting> sightings() const;
};

[[nodiscard]] NmeaLog read_nmea_log(std::istream& in, std::string_view source, const NmeaOptions& options = {});
/// The same, from a file; a file that cannot be opened is a tnav::Error naming it.
[[nodiscard]] NmeaLog read_nmea_log(const std::filesystem::path& file, const NmeaOptions& options = {});

/// The checksum of a sentence body (the characters between `$` and `*`).
[[nodiscard]] unsigned nmea_checksum(std::string_view body);
/// `$BODY*HH` with the checksum of BODY.
[[nodiscard]] std::string nmea_sentence(std::string_view body);

/// The format of an observation input, from its content.
enum class ObservationFormat
{
  csv,  ///< tnav's observation CSV (docs/user-guide.md, "File formats")
  nmea, ///< an NMEA 0183 stream as above
};

/// Looks at the first non-empty, non-comment line: a line starting with `$` (after an optional
/// byte order mark) is NMEA, anything else CSV. Reads from `in` and puts it back at the start
/// (needs a seekable stream).
[[nodiscard]] ObservationFormat detect_observation_format(std::istream& in);

} // namespace tnav
