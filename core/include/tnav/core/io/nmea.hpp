#pragma once
/// @file
/// Device input: a reader of the NMEA 0183 sentences of a GNSS/INS and of a Laser Technology
/// TruPulse range finder, interleaved in one stream (a log file, a FIFO, standard input or a serial
/// line), that turns each laser shot into a tnav::Sighting. With NmeaOptions::gpsd it reads
/// gpsd's JSON reports (gpsd.hpp) between the sentences, into the same fixes and samples.
///
/// Sentences read (any talker for the standard ones: `GP`, `GN`, `GL`, `GA`, `GB`, `IN`, `HE`...):
///
/// | sentence | fields used | becomes |
/// |---|---|---|
/// | `GGA` | time, lat, lon, quality, altitude, geoid separation | a fix; ellipsoidal height = altitude (above the geoid) + geoid separation |
/// | `RMC` | time, status, date | the date (NMEA gives only the time of day elsewhere) |
/// | `GST` | time, 1-sigma of latitude, longitude, altitude (metres) | the fix's position 1-sigma |
/// | `HDT` | true heading (degrees) | a heading sample at the stream clock |
/// | `THS` | true heading (degrees), mode | the same, for the modes A (autonomous) and E (estimated) |
/// | `PASHR` | time, true heading, roll, pitch (degrees), their 1-sigma (degrees) | an attitude sample |
/// | `PLTIT,HV` | horizontal distance, azimuth, inclination, slope distance; units F, Y or M | a laser shot |
/// | `PTNAV,TGT` | name, kind (`target` or `reference`), optional motion (`static` or `moving`) | the name, kind and motion of the following shots |
///
/// Framing: a line ends at LF, CR or CR LF. A sentence starts at `$` (or `!`, the encapsulation
/// of AIS) followed by an address of capital letters and digits; anything before it on the line
/// (a binary frame, text) is skipped and counted as noise, and the reading resynchronises at the
/// next `$` or `!`, so a line may hold several sentences. Repeated `$` before an address (`$$GNGGA`)
/// are one. Every sentence must carry its checksum (`*HH`, the XOR of the characters between `$`
/// and `*`, hexadecimal digits of either case). A sentence with a bad checksum or one that breaks
/// its own format (a field missing or out of its domain) is counted and reported with its line
/// number; a well-formed sentence tnav does not read (GSV, GSA, `PASHR,POS`, `!AIVDM`...) is only
/// counted by type; nothing in a stream is fatal.
///
/// Valid sentences that carry nothing to use are not errors: a GGA of quality 0 (no fix, its time
/// and position may be empty), a void RMC (status V or mode N, time and date may be empty), an HDT
/// or THS with an empty heading, a THS of mode V (not valid), M (manual) or S (simulator).
///
/// Fixes: a GGA of quality 7 (manual input) or 8 (simulator) is refused, so is quality 6 (dead
/// reckoning) if `refuse_dead_reckoning`, otherwise it is used and a note says so once. An empty
/// geoid separation means the altitude is above mean sea level as the receiver knows it: the
/// separation of the EGM96 geoid (tnav::Geoid) is added, and a note says so once; an empty
/// altitude unit beside a value is metres. A shot rejected for want of a fix says why the fixes
/// near it were refused.
///
/// Time: the stream clock is the time of the latest time-stamped sentence (GGA, RMC, GST, PASHR);
/// HDT, THS, PLTIT and PTNAV carry no time and are stamped with the clock. The date comes from an
/// RMC with status A, or from `NmeaOptions::date` for a log without one (an RMC's date then wins
/// from where it comes); a shot is rejected while there is no date. A time of day that goes back
/// by more than 12 hours is the next day.
///
/// A shot takes its observer position from the GGA fixes interpolated linearly to the shot's time
/// (between two fixes at most `max_fix_gap` apart, or the nearest fix if it is within
/// `max_fix_age`), its heading and pitch from the laser (the TruPulse's compass and inclinometer)
/// or, when the azimuth is empty or `attitude_source` is `ins`, from the INS samples interpolated
/// the same way (`max_attitude_gap`, `max_attitude_age`), and its range from the slope distance.
/// A shot without a recent enough fix or attitude is rejected with the reason. The shot keeps the
/// fix quality and the geoid separation of the fix nearest it (NmeaShot).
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
#include <chrono>
#include <iosfwd>
#include <limits>
#include <map>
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
  /// The UTC date of the stream's first day, for a log without RMC (until an RMC gives one).
  std::optional<std::chrono::year_month_day> date;
  /// Refuse GGA fixes of quality 6 (dead reckoning) instead of using them with a note.
  bool refuse_dead_reckoning = false;
  /// Fill an empty GGA geoid separation from EGM96 (tnav::Geoid); otherwise such fixes are refused.
  bool fill_geoid = true;
  /// The stream is gpsd's (`gpsd://`): its JSON reports (gpsd.hpp: TPV, ATT, SKY, GST) give the
  /// fixes, the date, the attitude, the position 1-sigma and the health, and the sentences of its
  /// devices that those reports carry (GGA, RMC, GST, HDT, THS) are counted (`gpsd_carried`), not
  /// read a second time; the laser's and tnav's sentences (PLTIT, PTNAV), and PASHR, which gpsd
  /// does not report, are read as in any stream. Off: a line starting with `{` is noise.
  bool gpsd = false;
};

/// What went wrong with one line of a stream.
enum class NmeaIssueKind
{
  bad_checksum, ///< no `*HH`, or a checksum that does not match
  malformed,    ///< a sentence with a field that is missing or out of its domain
  unknown,      ///< a well-formed sentence tnav does not read (e.g. GSV): counted, never an issue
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
  int fix_quality = 0;            ///< the GGA quality of the fix nearest the shot (1 GPS, 2 DGPS, 4 RTK, 6 DR...)
  double geoid_separation = 0;    ///< metres added to that fix's altitude to give its ellipsoidal height
  bool separation_from_geoid = false; ///< the GGA's separation was empty: the geoid model's was used
};

/// Counts of one stream.
struct NmeaCounts
{
  std::size_t lines = 0;        ///< lines read, empty ones included
  std::size_t sentences = 0;    ///< sentences tnav reads, read without an issue
  std::size_t shots = 0;        ///< accepted shots
  std::size_t bad_checksum = 0; ///< sentences without a checksum or with a wrong one
  std::size_t malformed = 0;    ///< sentences that break their own format
  std::size_t unknown = 0;      ///< well-formed sentences tnav does not read
  std::size_t rejected = 0;     ///< laser shots refused (no fix, attitude or date near them)
  std::size_t noise = 0;        ///< lines with bytes outside any sentence (binary frames, text)
  std::size_t first_noise_line = 0; ///< the first of them (0: none)
  std::size_t refused_fixes = 0;    ///< GGA of quality 0, 7, 8 (6 if asked), or no geoid for an empty separation
  std::size_t dead_reckoning = 0;   ///< GGA of quality 6 used as fixes
  std::size_t geoid_filled = 0;     ///< GGA whose empty separation was filled from the geoid model
  std::map<std::string, std::size_t> unknown_types; ///< the unknown sentences by type: "GSV", "PASHR,POS", "AIVDM"
  // gpsd streams only (NmeaOptions::gpsd); a malformed report counts as `malformed`.
  std::size_t gpsd_reports = 0; ///< TPV, ATT, SKY and GST reports read without an issue
  std::size_t gpsd_carried = 0; ///< device sentences passed through whose content the reports carry
  std::map<std::string, std::size_t> gpsd_unused; ///< other reports by class: "VERSION", "DEVICE", "WATCH"
};

/// The state of a live stream, for its health display: the latest GGA as the receiver gave it and
/// how far the latest usable fix and attitude sample are behind the stream clock.
struct NmeaHealth
{
  int gga_quality = -1;         ///< the fix quality of the latest GGA (or gpsd TPV) read (0 no fix ... 8 simulator); -1: none yet
  int satellites = -1;          ///< its satellites in use; -1: none yet or empty
  double hdop = std::numeric_limits<double>::quiet_NaN(); ///< its HDOP; NaN: none yet or empty
  std::size_t fixes = 0;             ///< GGA used as fixes
  std::size_t attitude_samples = 0;  ///< heading or pitch samples (PASHR, HDT, THS)
  /// Seconds the latest usable fix (attitude sample) is behind the stream clock; NaN: none yet.
  double fix_behind = std::numeric_limits<double>::quiet_NaN();
  double attitude_behind = std::numeric_limits<double>::quiet_NaN();
  std::size_t waiting = 0;      ///< shots waiting for the fix and attitude after them
  bool dated = false;           ///< the stream has a date (an RMC's or the one given)
  bool date_given = false;      ///< ... and it is the date given, no RMC's yet
};

/// What a GGA fix quality means: "GPS", "DGPS", "RTK fixed", "dead reckoning", ...
[[nodiscard]] std::string_view gga_quality_name(int quality);

/// The lines that sum up what a stream's counts do not warn about line by line: one per type of
/// unknown sentence, one for the noise; each starts with `source: `.
[[nodiscard]] std::vector<std::string> nmea_summary(const NmeaCounts& counts, std::string_view source);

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

  /// Reads one line (without its end of line; a trailing CR is ignored, a CR inside ends a line:
  /// a CR-only stream split at LF alone). Returns the shots it settled, oldest first. Never throws
  /// for the content of the line.
  std::vector<NmeaShot> feed(std::string_view line);
  /// Reads bytes as they come (any chunks): lines end at LF, CR or CR LF; a line is read when its
  /// end has come. Returns the shots settled, oldest first.
  std::vector<NmeaShot> feed_data(std::string_view bytes);
  /// Reads what `feed_data` holds of a last line without its end, then settles the shots still
  /// waiting, at the end of the stream.
  std::vector<NmeaShot> finish();
  /// Sets the date of the stream's first day (as NmeaOptions::date), e.g. from a shell command.
  void set_date(std::chrono::year_month_day date);

  [[nodiscard]] const NmeaCounts& counts() const noexcept;
  /// The stream's state now (the latest GGA, the age of the latest fix and attitude, the shots
  /// waiting).
  [[nodiscard]] NmeaHealth health() const;
  /// Bad checksums, malformed sentences and rejected shots, one per line concerned.
  [[nodiscard]] const std::vector<NmeaIssue>& issues() const noexcept;
  /// What the reader did that changes figures, said once per stream (`source:line: ...`): an
  /// empty geoid separation filled from the geoid model, dead-reckoning fixes used, a date given
  /// and an RMC's date that differs.
  [[nodiscard]] const std::vector<std::string>& notes() const noexcept;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A whole stream read to its end.
struct NmeaLog
{
  std::vector<NmeaShot> shots;
  std::vector<NmeaIssue> issues;
  std::vector<std::string> notes;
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
/// `YYYY-MM-DD` as a date; a tnav::ParseError naming `what` and the expected form otherwise.
[[nodiscard]] std::chrono::year_month_day parse_date(std::string_view text, std::string_view what);

/// The format of an observation input, from its content.
enum class ObservationFormat
{
  csv,  ///< tnav's observation CSV (docs/user-guide.md, "File formats")
  nmea, ///< an NMEA 0183 stream as above
};

/// By content, over the first 64 KiB: NMEA when the first non-empty, non-comment line starts with
/// `$` or `!` (after an optional byte order mark), or when those bytes hold a sentence with a
/// valid checksum anywhere (after a gpsd JSON preamble, binary frames or a few lines of text);
/// CSV otherwise. Reads from `in` and puts it back at the start (needs a seekable stream).
[[nodiscard]] ObservationFormat detect_observation_format(std::istream& in);

} // namespace tnav
