#pragma once
/// @file
/// gpsd's JSON reports, as the device-stream reader (nmea.hpp) takes them from a `gpsd://`
/// stream: one report a line, a JSON object with a `"class"` member. tnav reads four classes
/// (docs/user-guide.md, "gpsd"):
///
/// | class | members used | becomes |
/// |---|---|---|
/// | `TPV` | `time`, `mode`, `status`, `lat`, `lon`, `altHAE`, `altMSL` (or the older `alt`), `geoidSep` | a fix, the date, the fix quality |
/// | `ATT` | `time` (when given), `heading` (true, degrees), `pitch`, `roll` (degrees) | an attitude sample |
/// | `SKY` | `uSat` (or the `satellites` with `"used":true`), `hdop` | the stream's health |
/// | `GST` | `time`, `lat`, `lon`, `alt` (1-sigma, metres) | the fix's position 1-sigma |
///
/// Every other class (VERSION, DEVICES, WATCH, DEVICE, PPS, TOFF, AIS, ...) is decoded only as
/// far as its class. A member that is absent is left unknown; one of the wrong type or out of its
/// domain makes the whole report malformed.

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace tnav
{

/// The longest report line read; a longer one is skipped as malformed (gpsd's own are a few KiB).
inline constexpr std::size_t kMaxGpsdReport = 64 * 1024;

/// One decoded report. Angles in degrees, heights in metres; NaN (or -1) where the report gave no
/// value.
struct GpsdReport
{
  enum class Kind
  {
    tpv,
    att,
    sky,
    gst,
    other, ///< a class tnav does not read
  };
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

  Kind kind = Kind::other;
  std::string class_name;      ///< as the report gave it: "TPV", "VERSION", ...
  std::optional<double> time;  ///< seconds since 1970-01-01T00:00:00Z (UTC)
  // TPV
  int mode = 0;                ///< 0 unknown, 1 no fix, 2 2D, 3 3D
  int status = -1;             ///< gpsd's fix status (0 unknown, 1 GPS, 2 DGPS, 3 RTK fixed, ...); -1: absent
  double lat = kNone;
  double lon = kNone;
  double alt_hae = kNone;      ///< above the WGS84 ellipsoid
  double alt_msl = kNone;      ///< above mean sea level (`altMSL`, else the older `alt`)
  double geoid_sep = kNone;    ///< altHAE - altMSL
  // ATT
  double heading = kNone;      ///< true heading
  double pitch = kNone;
  double roll = kNone;
  // SKY
  int satellites_used = -1;
  double hdop = kNone;
  // GST
  double sigma_lat = kNone;
  double sigma_lon = kNone;
  double sigma_alt = kNone;
};

/// Decodes one line holding one report. A tnav::ParseError saying what is wrong for a line that
/// is not a JSON object with a string `class`, is longer than kMaxGpsdReport, or has a member tnav
/// reads of the wrong type or out of its domain. Never anything else (no other exception, no
/// crash) for any input.
[[nodiscard]] GpsdReport decode_gpsd_report(std::string_view line);

/// The GGA fix quality (nmea.hpp: 0 no fix, 1 GPS, 2 DGPS, 3 PPS, 4 RTK fixed, 5 RTK float,
/// 6 dead reckoning, 7 manual input, 8 simulator) of a TPV's `mode` and `status`: mode 0 or 1 is
/// 0; status 0 or absent is 1, 1 GPS is 1, 2 DGPS is 2, 3 RTK fixed is 4, 4 RTK float is 5, 5 dead
/// reckoning and 6 GNSS with dead reckoning are 6, 7 time only (a surveyed position) is 7,
/// 8 simulated is 8, 9 P(Y) is 3; any other status is 1.
[[nodiscard]] int gpsd_fix_quality(int mode, int status);

/// `2026-12-14T10:00:00.000Z` (fractions of a second optional, `Z` required) as seconds since
/// 1970; nothing when it is not such a time.
[[nodiscard]] std::optional<double> parse_gpsd_time(std::string_view text);

} // namespace tnav
