// The NMEA reader (tnav/core/io/nmea.hpp): the stream's clock and samples, the sentences it reads,
// the shots it settles, and the whole-stream helpers. The syntax of the fields is in
// nmea_fields.cpp, the framing of sentences in a line in nmea_framing.cpp.

#include <tnav/core/error.hpp>
#include <tnav/core/io/gpsd.hpp>
#include <tnav/core/io/nmea.hpp>
#include <tnav/core/validate.hpp>
#include <tnav/core/positioning.hpp>

#include "nmea_fields.hpp"
#include "nmea_framing.hpp"

#include <tnav/core/geoid.hpp>

#include <GeographicLib/Math.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <istream>

namespace tnav
{

using namespace nmea;

namespace
{

/// Samples older than this behind the clock are dropped: a waiting shot is settled once the clock
/// is past it by the largest gap (seconds), so a minute is ample.
constexpr double kKeepSeconds = 60;

/// The longest line kept whole by feed_data (bytes).
constexpr std::size_t kMaxLine = 1 << 20;

struct FixSample
{
  double t;
  Geodetic position;
  int quality = 1;
  double separation = 0;
  bool from_geoid = false;
};

/// A GGA that was read but not used as a fix, and why (for the reason of a rejected shot).
struct RefusedFix
{
  double t;
  std::size_t line;
  std::string reason;
  std::string_view from; ///< "GGA" or "gpsd TPV"
};

struct SigmaSample
{
  double t;
  double east, north, up;
};

struct HeadingSample
{
  double t;
  double heading;
};

struct TiltSample
{
  double t;
  double pitch, roll;
};

struct AttitudeSigmaSample
{
  double t;
  double heading, pitch;
};

Geodetic lerp(const Geodetic& a, const Geodetic& b, double f)
{
  return {a.lat + f * (b.lat - a.lat), a.lon + f * std::remainder(b.lon - a.lon, 360.0), a.h + f * (b.h - a.h)};
}

double lerp(double a, double b, double f)
{
  return a + f * (b - a);
}

HeadingSample lerp(const HeadingSample& a, const HeadingSample& b, double f)
{
  return {0, normalize_heading(a.heading + f * std::remainder(b.heading - a.heading, 360.0))};
}

TiltSample lerp(const TiltSample& a, const TiltSample& b, double f)
{
  return {0, lerp(a.pitch, b.pitch, f), lerp(a.roll, b.roll, f)};
}

FixSample lerp(const FixSample& a, const FixSample& b, double f)
{
  const FixSample& nearer = f <= 0.5 ? a : b;
  return {0, lerp(a.position, b.position, f), nearer.quality, nearer.separation, nearer.from_geoid};
}

/// The sample at `t`: interpolated between two at most `gap` apart, or the nearest within `age`;
/// otherwise nothing, and `why` says what was missing.
template <class Sample>
std::optional<Sample> sample_at(const std::deque<Sample>& samples, double t, double gap, double age,
  std::string_view what, std::string& why)
{
  const auto after = std::lower_bound(
    samples.begin(), samples.end(), t, [](const Sample& s, double time) { return s.t < time; });
  const Sample* next = after == samples.end() ? nullptr : &*after;
  const Sample* prev = after == samples.begin() ? nullptr : &*(after - 1);
  if (next != nullptr && next->t == t)
  {
    return *next;
  }
  if (prev != nullptr && next != nullptr && next->t - prev->t <= gap)
  {
    Sample s = lerp(*prev, *next, (t - prev->t) / (next->t - prev->t));
    s.t = t;
    return s;
  }
  const Sample* nearest = prev;
  if (nearest == nullptr || (next != nullptr && next->t - t < t - prev->t))
  {
    nearest = next;
  }
  if (nearest != nullptr && std::abs(nearest->t - t) <= age)
  {
    return *nearest;
  }
  if (nearest == nullptr)
  {
    why = fmt::format("no {} in the stream yet", what);
  }
  else
  {
    why = fmt::format("no {} within {:g} s of the shot (the nearest is {:.2f} s away)", what, age, std::abs(nearest->t - t));
  }
  return std::nullopt;
}

/// The sample nearest `t` within `age`, for the 1-sigma figures (not interpolated).
template <class Sample>
const Sample* nearest_within(const std::deque<Sample>& samples, double t, double age)
{
  const Sample* best = nullptr;
  for (const Sample& s : samples)
  {
    if (std::abs(s.t - t) <= age && (best == nullptr || std::abs(s.t - t) < std::abs(best->t - t)))
    {
      best = &s;
    }
  }
  return best;
}

template <class Sample>
void insert_sorted(std::deque<Sample>& samples, Sample s, double clock)
{
  auto at = std::upper_bound(
    samples.begin(), samples.end(), s.t, [](double time, const Sample& x) { return time < x.t; });
  samples.insert(at, s);
  while (samples.size() > 2 && samples.front().t < clock - kKeepSeconds)
  {
    samples.pop_front();
  }
}

struct PendingShot
{
  double t = 0;
  std::size_t line = 0;
  std::string name;
  SightingKind kind = SightingKind::target;
  std::optional<Motion> motion;
  double azimuth = kNaN;     ///< degrees, NaN when the laser gave none
  double inclination = kNaN; ///< degrees, NaN when the laser gave none
  double slope = kNaN;       ///< metres
  double horizontal = kNaN;  ///< metres
};

} // namespace

std::string_view to_string(NmeaIssueKind kind)
{
  switch (kind)
  {
  case NmeaIssueKind::bad_checksum:
    return "bad checksum";
  case NmeaIssueKind::malformed:
    return "malformed";
  case NmeaIssueKind::unknown:
    return "unknown sentence";
  case NmeaIssueKind::rejected:
    return "rejected shot";
  }
  return "issue";
}

struct NmeaReader::Impl
{
  std::string source;
  NmeaOptions options;
  NmeaCounts counts;
  std::vector<NmeaIssue> issues;
  std::vector<std::string> notes;

  double clock = kNaN; ///< seconds since the first day of the stream, 00:00 UTC
  int day = 0;         ///< days since the stream's first day
  std::optional<double> epoch; ///< seconds since 1970 of the stream's first day, from RMC or the date given
  bool epoch_given = false;    ///< the epoch is the date given, no RMC's yet

  std::deque<FixSample> fixes;
  std::deque<RefusedFix> refused;
  std::deque<SigmaSample> position_sigmas;
  std::deque<HeadingSample> headings;
  std::deque<TiltSample> tilts;
  std::deque<AttitudeSigmaSample> attitude_sigmas;
  std::deque<PendingShot> pending;

  std::string name;
  SightingKind kind = SightingKind::target;
  std::optional<Motion> motion; ///< PTNAV's motion field, for the shots it names
  std::size_t numbered = 0;

  std::size_t line = 0;
  std::string partial;    ///< feed_data: the start of a line whose end has not come
  bool after_cr = false;  ///< feed_data: the last byte was a CR (a LF next ends no line)
  std::string_view fix_from = "GGA"; ///< what the fix being read comes from, for refusals
  bool noted_geoid = false;
  bool noted_dead_reckoning = false;
  bool noted_date = false;

  int gga_quality = -1;
  int satellites = -1;
  double hdop = kNaN;
  std::size_t fix_count = 0;
  std::size_t attitude_count = 0;
  double last_fix = kNaN;      ///< stream time of the latest usable fix
  double last_attitude = kNaN; ///< ... of the latest attitude sample

  void set_date(std::chrono::year_month_day date)
  {
    epoch = static_cast<double>(std::chrono::sys_days{date}.time_since_epoch().count()) * 86400.0;
    epoch_given = true;
  }

  void note(const std::string& text)
  {
    notes.push_back(fmt::format("{}:{}: {}", source, line, text));
  }

  void issue(NmeaIssueKind k, std::size_t at, const std::string& message)
  {
    switch (k)
    {
    case NmeaIssueKind::bad_checksum:
      ++counts.bad_checksum;
      break;
    case NmeaIssueKind::malformed:
      ++counts.malformed;
      break;
    case NmeaIssueKind::unknown:
      ++counts.unknown;
      ++counts.unknown_types[message];
      return; // counted by type, not an issue of its line
    case NmeaIssueKind::rejected:
      ++counts.rejected;
      break;
    }
    issues.push_back({at, k, fmt::format("{}:{}: {}", source, at, message)});
  }

  /// The stream time of a time of day, rolling over midnight.
  double stream_time(double tod)
  {
    double t = day * 86400.0 + tod;
    if (!std::isnan(clock))
    {
      if (t < clock - 43200)
      {
        ++day;
        t += 86400;
      }
      else if (t > clock + 43200 && day > 0)
      {
        t -= 86400; // a late sentence from before midnight
      }
    }
    clock = std::isnan(clock) ? t : std::max(clock, t);
    return t;
  }

  [[nodiscard]] bool needs_ins_heading(const PendingShot& s) const
  {
    return options.attitude_source == AttitudeSource::ins || std::isnan(s.azimuth);
  }
  [[nodiscard]] bool needs_ins_pitch(const PendingShot& s) const
  {
    return options.attitude_source == AttitudeSource::ins || std::isnan(s.inclination);
  }

  std::vector<NmeaShot> settle(bool final)
  {
    std::vector<NmeaShot> out;
    const double wait = std::max(options.max_fix_gap, options.max_attitude_gap);
    while (!pending.empty())
    {
      const PendingShot& s = pending.front();
      const auto covered = [&](const auto& samples) { return !samples.empty() && samples.back().t >= s.t; };
      const bool ready = final || clock > s.t + wait ||
                         (covered(fixes) && (!needs_ins_heading(s) || covered(headings)) &&
                           (!needs_ins_pitch(s) || covered(tilts)));
      if (!ready)
      {
        break;
      }
      if (auto shot = resolve(s))
      {
        out.push_back(std::move(*shot));
      }
      pending.pop_front();
    }
    return out;
  }

  /// Why no fix near `t` was usable, when a GGA near it was refused; empty otherwise.
  [[nodiscard]] std::string refused_near(double t) const
  {
    const RefusedFix* best = nullptr;
    const double window = std::max(options.max_fix_gap, options.max_fix_age);
    for (const RefusedFix& r : refused)
    {
      if (std::abs(r.t - t) <= window && (best == nullptr || std::abs(r.t - t) < std::abs(best->t - t)))
      {
        best = &r;
      }
    }
    if (best == nullptr)
    {
      return {};
    }
    return fmt::format("no usable GNSS fix near the shot: the {} at line {} ({:.2f} s from it) was refused: {}",
      best->from, best->line, std::abs(best->t - t), best->reason);
  }

  std::optional<NmeaShot> resolve(const PendingShot& s)
  {
    const auto reject = [&](const std::string& why) {
      issue(NmeaIssueKind::rejected, s.line, fmt::format("shot of '{}' rejected: {}", s.name, why));
      return std::nullopt;
    };
    if (!epoch)
    {
      return reject("no date yet (the date comes from an RMC sentence with status A, or from gpsd's TPV reports; "
                    "for a log without RMC give its date with --date YYYY-MM-DD to import or nmea2csv, or with "
                    "the survey shell's 'date YYYY-MM-DD' command)");
    }
    std::string why;
    const auto fix = sample_at(fixes, s.t, options.max_fix_gap, options.max_fix_age, "GNSS fix (GGA)", why);
    if (!fix)
    {
      const std::string refusal = refused_near(s.t);
      return reject(refusal.empty() ? why : refusal);
    }
    Attitude attitude;
    attitude.heading = s.azimuth;
    attitude.pitch = s.inclination;
    if (needs_ins_heading(s))
    {
      const auto h = sample_at(headings, s.t, options.max_attitude_gap, options.max_attitude_age,
        "INS heading (PASHR, HDT or THS)", why);
      if (!h)
      {
        return reject(why);
      }
      attitude.heading = h->heading;
    }
    const auto tilt = sample_at(tilts, s.t, options.max_attitude_gap, options.max_attitude_age,
      "INS pitch (PASHR)", why);
    if (needs_ins_pitch(s))
    {
      if (!tilt)
      {
        return reject(why);
      }
      attitude.pitch = tilt->pitch;
    }
    attitude.roll = tilt ? tilt->roll : 0.0;
    double range = s.slope;
    if (std::isnan(range))
    {
      // The TruPulse always sends SD; a log edited by hand may have only HD.
      range = s.horizontal / GeographicLib::Math::cosd(attitude.pitch);
    }
    NmeaShot shot;
    shot.sighting.observation = Observation{*epoch + s.t, fix->position, attitude, range};
    shot.sighting.kind = s.kind;
    shot.sighting.name = s.name;
    shot.sighting.line = s.line;
    shot.sighting.motion = s.motion;
    shot.fix_quality = fix->quality;
    shot.geoid_separation = fix->separation;
    shot.separation_from_geoid = fix->from_geoid;
    try
    {
      validate(shot.sighting.observation);
    }
    catch (const ParseError& e)
    {
      return reject(e.what());
    }
    if (const auto* p = nearest_within(position_sigmas, s.t, options.max_fix_gap))
    {
      shot.sigma.east = p->east;
      shot.sigma.north = p->north;
      shot.sigma.up = p->up;
    }
    if (const auto* a = nearest_within(attitude_sigmas, s.t, options.max_attitude_gap))
    {
      if (needs_ins_heading(s))
      {
        shot.sigma.heading = a->heading;
      }
      if (needs_ins_pitch(s))
      {
        shot.sigma.pitch = a->pitch;
      }
    }
    ++counts.shots;
    return shot;
  }

  /// One line, split at the CRs it may hold (a CR-only stream read by lines ending at LF).
  std::vector<NmeaShot> feed(std::string_view raw)
  {
    std::vector<NmeaShot> out;
    std::size_t start = 0;
    while (true)
    {
      const std::size_t cr = raw.find('\r', start);
      append(out, physical(raw.substr(start, cr == std::string_view::npos ? cr : cr - start)));
      if (cr == std::string_view::npos || cr + 1 == raw.size())
      {
        break; // the end, or a CR LF's CR
      }
      start = cr + 1;
    }
    return out;
  }

  std::vector<NmeaShot> feed_data(std::string_view bytes)
  {
    std::vector<NmeaShot> out;
    std::size_t start = 0;
    for (std::size_t i = 0; i < bytes.size(); ++i)
    {
      const char c = bytes[i];
      if (c != '\n' && c != '\r')
      {
        continue;
      }
      if (c == '\n' && after_cr && i == start && partial.empty())
      {
        after_cr = false; // the LF of a CR LF
        start = i + 1;
        continue;
      }
      append_capped(bytes.substr(start, i - start));
      append(out, physical(partial));
      partial.clear();
      after_cr = c == '\r';
      start = i + 1;
    }
    if (start < bytes.size())
    {
      append_capped(bytes.substr(start));
      after_cr = false;
    }
    return out;
  }

  /// A line longer than kMaxLine is cut there (what follows, to its end, is dropped): a stream
  /// without ends of line cannot make the reader hold it all.
  void append_capped(std::string_view bytes)
  {
    if (partial.size() < kMaxLine)
    {
      partial.append(bytes.substr(0, kMaxLine - partial.size()));
    }
  }

  static void append(std::vector<NmeaShot>& out, std::vector<NmeaShot> more)
  {
    for (NmeaShot& s : more)
    {
      out.push_back(std::move(s));
    }
  }

  std::vector<NmeaShot> physical(std::string_view raw)
  {
    ++line;
    ++counts.lines;
    std::string_view text = trim(raw);
    if (line == 1 && text.starts_with("\xEF\xBB\xBF"))
    {
      text.remove_prefix(3);
    }
    if (text.empty() || text.front() == '#')
    {
      return {};
    }
    if (options.gpsd && text.front() == '{')
    {
      report(text);
      return settle(false);
    }
    const Framing framing = frame_line(text);
    if (framing.noise)
    {
      ++counts.noise;
      if (counts.first_noise_line == 0)
      {
        counts.first_noise_line = line;
      }
    }
    for (const Piece& piece : framing.pieces)
    {
      try
      {
        check(piece);
        if (sentence(piece))
        {
          ++counts.sentences;
        }
      }
      catch (const FieldError& e)
      {
        issue(e.kind, line, e.message);
      }
    }
    return settle(false);
  }

  static void check(const Piece& piece)
  {
    switch (piece.kind)
    {
    case Piece::Kind::sentence:
      return;
    case Piece::Kind::no_checksum:
      fail(fmt::format("{} has no checksum (expected *HH at the end)", quote(piece.text)), NmeaIssueKind::bad_checksum);
    case Piece::Kind::bad_digits:
      fail(fmt::format("checksum {} is not two hexadecimal digits", quote(piece.given)), NmeaIssueKind::bad_checksum);
    case Piece::Kind::mismatch:
      fail(fmt::format("checksum {} does not match the sentence (computed {:02X})", quote(piece.given), piece.computed),
        NmeaIssueKind::bad_checksum);
    }
  }

  /// Reads one sentence with a good checksum: true if it is one tnav reads, false if it is
  /// counted as unknown; a FieldError if it breaks its format.
  bool sentence(const Piece& piece)
  {
    std::vector<std::string_view> f = split(piece.body);
    const std::string_view address = f[0];
    const auto unknown = [&](std::string type) {
      ++counts.unknown;
      ++counts.unknown_types[std::move(type)];
      return false;
    };
    if (piece.lead == '!')
    {
      return unknown(std::string(address)); // AIS and other encapsulated data
    }
    const bool talker = address.size() == 5 && std::all_of(address.begin(), address.end(), [](char c) {
      return c >= 'A' && c <= 'Z';
    }) && address[0] != 'P';
    const std::string_view type = talker ? address.substr(2) : address;
    if (options.gpsd && talker && (type == "GGA" || type == "RMC" || type == "GST" || type == "HDT" || type == "THS"))
    {
      ++counts.gpsd_carried; // gpsd's TPV, GST and ATT reports carry them
      return false;
    }
    const auto letter = [&](std::size_t i) { return f.size() > i && !f[i].empty() && f[i][0] >= 'A' && f[i][0] <= 'Z'; };
    if (type == "GGA")
    {
      gga(f);
    }
    else if (type == "RMC")
    {
      rmc(f);
    }
    else if (type == "GST")
    {
      gst(f);
    }
    else if (type == "HDT")
    {
      hdt(f);
    }
    else if (type == "THS")
    {
      ths(f);
    }
    else if (address == "PASHR")
    {
      if (letter(1))
      {
        return unknown(fmt::format("PASHR,{}", f[1])); // Ashtech's own messages: POS, XMG, LTN, ATT...
      }
      pashr(f);
    }
    else if (address == "PLTIT")
    {
      if (f.size() < 2 || f[1] != "HV")
      {
        return unknown(fmt::format("PLTIT,{}", f.size() < 2 ? "" : f[1]));
      }
      pltit(f);
    }
    else if (address == "PTNAV")
    {
      if (f.size() < 2 || f[1] != "TGT")
      {
        return unknown(fmt::format("PTNAV,{}", f.size() < 2 ? "" : f[1]));
      }
      ptnav(f);
    }
    else
    {
      return unknown(std::string(type));
    }
    return true;
  }

  static void need(const std::vector<std::string_view>& f, std::size_t count, std::string_view sentence)
  {
    if (f.size() < count)
    {
      fail(fmt::format("{} has {} fields (expected at least {})", sentence, f.size() - 1, count - 1));
    }
  }

  void refuse_fix(double t, std::string reason)
  {
    ++counts.refused_fixes;
    refused.push_back({t, line, std::move(reason), fix_from});
    while (refused.size() > 2 && refused.front().t < clock - kKeepSeconds)
    {
      refused.pop_front();
    }
  }

  void gga(const std::vector<std::string_view>& f)
  {
    need(f, 13, "GGA");
    fix_from = "GGA";
    const std::string_view q = f[6];
    if (q.size() != 1 || q[0] < '0' || q[0] > '9')
    {
      fail(fmt::format("GGA fix quality: {} (expected a digit, 0 to 9)", quote(q)));
    }
    const int quality = q[0] - '0';
    gga_quality = quality;
    satellites = -1;
    hdop = kNaN;
    // Shown as the stream's health only: a field that does not read is left unknown, not an error.
    if (int n = 0; std::from_chars(f[7].data(), f[7].data() + f[7].size(), n).ptr == f[7].data() + f[7].size() &&
                   !f[7].empty() && n >= 0)
    {
      satellites = n;
    }
    if (double d = 0; std::from_chars(f[8].data(), f[8].data() + f[8].size(), d).ptr == f[8].data() + f[8].size() &&
                      !f[8].empty() && d >= 0)
    {
      hdop = d;
    }
    if (quality == 0)
    {
      // No fix: nothing to position from, and nothing wrong with the sentence (its time may be empty).
      if (!f[1].empty())
      {
        refuse_fix(stream_time(time_of_day(f[1], "GGA")), "fix quality 0 (the receiver had no fix)");
      }
      return;
    }
    const double tod = time_of_day(f[1], "GGA");
    const double lat = angle_dm(f[2], f[3], "GGA", true);
    const double lon = angle_dm(f[4], f[5], "GGA", false);
    const double altitude = required_number(f[9], "GGA", "altitude");
    if (!f[10].empty() && f[10] != "M")
    {
      fail(fmt::format("GGA altitude unit: {} (expected M, or empty for metres)", quote(f[10])));
    }
    double separation = number(f[11], "GGA", "geoid separation");
    if (!std::isnan(separation) && !f[12].empty() && f[12] != "M")
    {
      fail(fmt::format("GGA geoid separation unit: {} (expected M, or empty for metres)", quote(f[12])));
    }
    const double t = stream_time(tod);
    switch (quality)
    {
    case 7:
      return refuse_fix(t, "fix quality 7 (manual input): not a measured position");
    case 8:
      return refuse_fix(t, "fix quality 8 (simulator): not a measured position");
    default:
      break;
    }
    add_fix(t, lat, lon, altitude, separation, quality, "GGA", "GGA geoid separation empty");
  }

  /// A fix of quality 1 to 6 at stream time `t` from `from` (GGA or gpsd TPV): `separation` NaN
  /// means the altitude is above mean sea level with no separation given (`empty` says so in the
  /// note).
  void add_fix(double t, double lat, double lon, double altitude, double separation, int quality,
    std::string_view from, std::string_view empty)
  {
    if (quality == 6 && options.refuse_dead_reckoning)
    {
      return refuse_fix(t, "fix quality 6 (dead reckoning), refused as asked");
    }
    const bool from_geoid = std::isnan(separation);
    if (from_geoid)
    {
      if (!options.fill_geoid)
      {
        return refuse_fix(t, "its geoid separation is empty (the ellipsoidal height is altitude + separation; "
                             "filling it from the geoid model is off)");
      }
      try
      {
        const Geoid& geoid = Geoid::egm96();
        separation = geoid.separation(lat, lon);
        if (!noted_geoid)
        {
          noted_geoid = true;
          note(fmt::format("{}: the altitude is taken as above mean sea level and the separation of {} added "
                           "({:.3f} m here), for every such fix of the stream",
            empty, geoid.name(), separation));
        }
      }
      catch (const Error& e)
      {
        return refuse_fix(t, fmt::format("its geoid separation is empty and the geoid model is unavailable: {}", e.what()));
      }
      ++counts.geoid_filled;
    }
    if (quality == 6)
    {
      ++counts.dead_reckoning;
      if (!noted_dead_reckoning)
      {
        noted_dead_reckoning = true;
        note(fmt::format("{} fix quality 6 (dead reckoning) used as survey fixes (counted as dead_reckoning; "
                         "--refuse-dead-reckoning refuses them)",
          from));
      }
    }
    insert_sorted(fixes, FixSample{t, Geodetic{lat, lon, altitude + separation}, quality, separation, from_geoid}, clock);
    ++fix_count;
    last_fix = std::isnan(last_fix) ? t : std::max(last_fix, t);
  }

  /// One of gpsd's JSON reports (NmeaOptions::gpsd).
  void report(std::string_view text)
  {
    GpsdReport r;
    try
    {
      r = decode_gpsd_report(text);
      switch (r.kind)
      {
      case GpsdReport::Kind::tpv:
        tpv(r);
        break;
      case GpsdReport::Kind::att:
        att(r);
        break;
      case GpsdReport::Kind::sky:
        satellites = r.satellites_used;
        hdop = r.hdop;
        break;
      case GpsdReport::Kind::gst:
        if (r.time)
        {
          const double t = report_time(*r.time, false);
          insert_sorted(position_sigmas, SigmaSample{t, r.sigma_lon, r.sigma_lat, r.sigma_alt}, clock);
        }
        break;
      case GpsdReport::Kind::other:
        ++counts.gpsd_unused[r.class_name];
        return;
      }
      ++counts.gpsd_reports;
    }
    catch (const ParseError& e)
    {
      issue(NmeaIssueKind::malformed, line, e.what());
    }
    catch (const FieldError& e)
    {
      issue(e.kind, line, e.message);
    }
  }

  /// The stream time of a report's UTC time (seconds since 1970); with `dates`, the stream's
  /// date is taken from it as from an RMC.
  double report_time(double utc, bool dates)
  {
    const double days = std::floor(utc / 86400.0);
    const double tod = utc - days * 86400.0;
    const double t = stream_time(tod);
    if (dates)
    {
      const double from_report = days * 86400.0 + tod - t;
      if (epoch_given && !noted_date && std::abs(from_report - *epoch) > 1)
      {
        noted_date = true;
        const auto ymd = std::chrono::year_month_day{std::chrono::sys_days{std::chrono::days{static_cast<int>(days)}}};
        note(fmt::format("the date {:04}-{:02}-{:02} of gpsd's TPV is not the date given: gpsd's is used from here",
          static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day())));
      }
      epoch = from_report;
      epoch_given = false;
    }
    return t;
  }

  void tpv(const GpsdReport& r)
  {
    const int quality = gpsd_fix_quality(r.mode, r.status);
    gga_quality = quality;
    fix_from = "gpsd TPV";
    if (!r.time)
    {
      return; // gpsd reports before it knows the time (e.g. a GGA before the cycle's RMC): nothing to place
    }
    const double t = report_time(*r.time, r.mode >= 2);
    if (r.mode < 2)
    {
      return refuse_fix(t, fmt::format("gpsd TPV mode {} (no fix)", r.mode));
    }
    if (r.mode == 2)
    {
      return refuse_fix(t, "gpsd TPV mode 2 (a 2D fix: its height is not measured)");
    }
    if (std::isnan(r.lat) || std::isnan(r.lon))
    {
      fail("gpsd TPV of mode 3 without lat and lon (expected both, in degrees)");
    }
    switch (quality)
    {
    case 7:
      return refuse_fix(t, fmt::format("gpsd TPV status {} (time only, a surveyed position): not a measured position", r.status));
    case 8:
      return refuse_fix(t, "gpsd TPV status 8 (simulated): not a measured position");
    default:
      break;
    }
    // The ellipsoidal height: altHAE; else altMSL + geoidSep; else altMSL + the geoid model's.
    if (!std::isnan(r.alt_hae))
    {
      const double sep = !std::isnan(r.geoid_sep) ? r.geoid_sep : (!std::isnan(r.alt_msl) ? r.alt_hae - r.alt_msl : 0.0);
      return add_fix(t, r.lat, r.lon, r.alt_hae - sep, sep, quality, "gpsd TPV", "");
    }
    if (std::isnan(r.alt_msl))
    {
      return refuse_fix(t, "gpsd TPV of mode 3 without a height (expected altHAE, or altMSL)");
    }
    add_fix(t, r.lat, r.lon, r.alt_msl, r.geoid_sep, quality, "gpsd TPV",
      "gpsd TPV without altHAE or geoidSep");
  }

  void att(const GpsdReport& r)
  {
    double t = clock;
    if (r.time)
    {
      t = report_time(*r.time, false);
    }
    else if (std::isnan(clock))
    {
      fail("gpsd ATT before any time-stamped report: its time is unknown");
    }
    if (!std::isnan(r.heading))
    {
      insert_sorted(headings, HeadingSample{t, normalize_heading(r.heading)}, clock);
    }
    if (!std::isnan(r.pitch))
    {
      insert_sorted(tilts, TiltSample{t, r.pitch, std::isnan(r.roll) ? 0.0 : r.roll}, clock);
    }
    if (!std::isnan(r.heading) || !std::isnan(r.pitch))
    {
      attitude_sample(t);
    }
  }

  std::chrono::year_month_day rmc_date(std::string_view date) const
  {
    const auto digit = [&](std::size_t i) { return date[i] >= '0' && date[i] <= '9' ? date[i] - '0' : -100; };
    std::chrono::year_month_day ymd{};
    if (date.size() == 6)
    {
      const int yy = digit(4) * 10 + digit(5);
      ymd = std::chrono::year_month_day{std::chrono::year{yy < 80 ? 2000 + yy : 1900 + yy},
        std::chrono::month{static_cast<unsigned>(std::max(0, digit(2) * 10 + digit(3)))},
        std::chrono::day{static_cast<unsigned>(std::max(0, digit(0) * 10 + digit(1)))}};
    }
    if (date.size() != 6 || !ymd.ok() || digit(4) < 0 || digit(5) < 0)
    {
      fail(fmt::format("RMC date: {} (expected ddmmyy)", quote(date)));
    }
    return ymd;
  }

  void rmc(const std::vector<std::string_view>& f)
  {
    need(f, 10, "RMC");
    const std::string_view status = f[2];
    if (status != "A" && status != "V")
    {
      fail(fmt::format("RMC status: {} (expected A or V)", quote(status)));
    }
    // NMEA 2.3 and later: the mode after the magnetic variation; N is "data not valid".
    const bool void_fix = status == "V" || (f.size() > 12 && f[12] == "N");
    if (void_fix)
    {
      // A void RMC says the receiver has no fix yet: its time and date may be empty.
      if (!f[9].empty())
      {
        (void)rmc_date(f[9]);
      }
      if (!f[1].empty())
      {
        stream_time(time_of_day(f[1], "RMC"));
      }
      return;
    }
    const double tod = time_of_day(f[1], "RMC");
    const std::chrono::year_month_day ymd = rmc_date(f[9]);
    const double t = stream_time(tod);
    const double days = static_cast<double>(std::chrono::sys_days{ymd}.time_since_epoch().count());
    const double from_rmc = days * 86400.0 + tod - t;
    if (epoch_given && !noted_date && std::abs(from_rmc - *epoch) > 1)
    {
      noted_date = true;
      note(fmt::format("the RMC's date {:04}-{:02}-{:02} is not the date given: the RMC's is used from here",
        static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day())));
    }
    epoch = from_rmc;
    epoch_given = false;
  }

  void gst(const std::vector<std::string_view>& f)
  {
    need(f, 9, "GST");
    if (f[1].empty())
    {
      return; // no time: nothing to attach the figures to (receivers send this before a fix)
    }
    const double tod = time_of_day(f[1], "GST");
    const double lat = sigma_field(f[6], "GST", "latitude 1-sigma");
    const double lon = sigma_field(f[7], "GST", "longitude 1-sigma");
    const double alt = sigma_field(f[8], "GST", "altitude 1-sigma");
    const double t = stream_time(tod);
    insert_sorted(position_sigmas, SigmaSample{t, lon, lat, alt}, clock);
  }

  void heading_sample(double h, std::string_view sentence)
  {
    if (std::isnan(clock))
    {
      fail(fmt::format("{} before any time-stamped sentence: its time is unknown", sentence));
    }
    insert_sorted(headings, HeadingSample{clock, h}, clock);
    attitude_sample(clock);
  }

  void attitude_sample(double t)
  {
    ++attitude_count;
    last_attitude = std::isnan(last_attitude) ? t : std::max(last_attitude, t);
  }

  void hdt(const std::vector<std::string_view>& f)
  {
    need(f, 3, "HDT");
    const double h = heading_field(f[1], "HDT", "heading");
    if (std::isnan(h))
    {
      return; // no heading: the INS is not aligned
    }
    if (f[2] != "T")
    {
      fail(fmt::format("HDT heading reference: {} (expected T, true)", quote(f[2])));
    }
    heading_sample(h, "HDT");
  }

  void ths(const std::vector<std::string_view>& f)
  {
    need(f, 3, "THS");
    const double h = heading_field(f[1], "THS", "heading");
    const std::string_view mode = f[2];
    if (mode != "A" && mode != "E" && mode != "M" && mode != "S" && mode != "V")
    {
      fail(fmt::format("THS mode: {} (expected A, E, M, S or V)", quote(mode)));
    }
    if (std::isnan(h) || mode == "V" || mode == "M" || mode == "S")
    {
      return; // not valid, or not measured (manual input, simulator): nothing to use
    }
    heading_sample(h, "THS");
  }

  void pashr(const std::vector<std::string_view>& f)
  {
    need(f, 6, "PASHR");
    const double tod = time_of_day(f[1], "PASHR");
    const double heading = heading_field(f[2], "PASHR", "heading");
    if (!f[3].empty() && f[3] != "T")
    {
      fail(fmt::format("PASHR heading reference: {} (expected T, true)", quote(f[3])));
    }
    const double roll = number(f[4], "PASHR", "roll");
    const double pitch = number(f[5], "PASHR", "pitch");
    if (!std::isnan(pitch) && std::abs(pitch) > 90)
    {
      fail(fmt::format("PASHR pitch: {} (expected degrees in [-90, 90])", quote(f[5])));
    }
    if (!std::isnan(roll) && std::abs(roll) > 180)
    {
      fail(fmt::format("PASHR roll: {} (expected degrees in [-180, 180])", quote(f[4])));
    }
    const double sigma_pitch = f.size() > 8 ? sigma_field(f[8], "PASHR", "pitch 1-sigma") : kNaN;
    const double sigma_heading = f.size() > 9 ? sigma_field(f[9], "PASHR", "heading 1-sigma") : kNaN;
    const double t = stream_time(tod);
    if (!std::isnan(heading))
    {
      insert_sorted(headings, HeadingSample{t, heading}, clock);
    }
    if (!std::isnan(pitch))
    {
      insert_sorted(tilts, TiltSample{t, pitch, std::isnan(roll) ? 0.0 : roll}, clock);
    }
    if (!std::isnan(heading) || !std::isnan(pitch))
    {
      attitude_sample(t);
    }
    insert_sorted(attitude_sigmas, AttitudeSigmaSample{t, sigma_heading, sigma_pitch}, clock);
  }

  void pltit(std::vector<std::string_view> f)
  {
    if (f.size() == 11 && f[10].empty())
    {
      f.pop_back(); // the TruPulse 360 puts a comma before the checksum
    }
    if (f.size() != 10)
    {
      fail(fmt::format("PLTIT,HV has {} fields (expected 9: HD, unit, AZ, D, INC, D, SD, unit)", f.size() - 1));
    }
    PendingShot s;
    s.line = line;
    s.horizontal = distance_unit(f[3], number(f[2], "PLTIT", "horizontal distance"), "horizontal distance");
    s.azimuth = heading_field(f[4], "PLTIT", "azimuth");
    degree_unit(f[5], s.azimuth, "azimuth");
    s.inclination = number(f[6], "PLTIT", "inclination");
    degree_unit(f[7], s.inclination, "inclination");
    if (!std::isnan(s.inclination) && std::abs(s.inclination) > 90)
    {
      fail(fmt::format("PLTIT inclination: {} (expected degrees in [-90, 90])", quote(f[6])));
    }
    s.slope = distance_unit(f[9], number(f[8], "PLTIT", "slope distance"), "slope distance");
    if (std::isnan(s.slope) && std::isnan(s.horizontal))
    {
      fail("PLTIT,HV has no distance (expected the slope distance, or the horizontal one)");
    }
    if (s.slope <= 0 || s.horizontal < 0)
    {
      fail(fmt::format("PLTIT distance: {} (expected metres > 0)", quote(s.slope <= 0 ? f[8] : f[2])));
    }
    if (std::isnan(clock))
    {
      fail("PLTIT shot before any time-stamped sentence: its time is unknown", NmeaIssueKind::rejected);
    }
    s.t = clock;
    if (name.empty())
    {
      s.name = fmt::format("{}{}", options.default_prefix, ++numbered);
      s.kind = SightingKind::target;
    }
    else
    {
      s.name = name;
      s.kind = kind;
      s.motion = motion;
    }
    pending.push_back(std::move(s));
  }

  void ptnav(const std::vector<std::string_view>& f)
  {
    need(f, 3, "PTNAV,TGT");
    if (f.size() > 5)
    {
      fail(fmt::format("PTNAV,TGT has {} fields (expected NAME, KIND and optionally MOTION)", f.size() - 2));
    }
    const std::string_view n = trim(f[2]);
    const std::string_view k = f.size() > 3 ? f[3] : std::string_view{};
    SightingKind parsed = SightingKind::target;
    if (k == "reference" || k == "R")
    {
      parsed = SightingKind::reference;
    }
    else if (!k.empty() && k != "target" && k != "T")
    {
      fail(fmt::format("PTNAV kind: {} (expected target, T, reference or R)", quote(k)));
    }
    if (const auto problem = name_problem(n))
    {
      fail(fmt::format("PTNAV name: {} is not a valid name ({}; expected printable UTF-8 text)", quoted_value(n), *problem));
    }
    if (n.empty() && parsed == SightingKind::reference)
    {
      fail("PTNAV name: empty for a reference (expected the reference point's name)");
    }
    std::optional<Motion> given;
    if (f.size() > 4 && !f[4].empty())
    {
      given = parse_motion(f[4]);
      if (!given)
      {
        fail(fmt::format("PTNAV motion: {} (expected static, moving or empty)", quote(f[4])));
      }
      if (parsed == SightingKind::reference)
      {
        fail("PTNAV motion: given for a reference (expected it empty: a reference point does not move)");
      }
    }
    name = std::string(n);
    kind = parsed;
    motion = given;
  }
};

NmeaReader::NmeaReader(std::string source, NmeaOptions options) : impl_(std::make_unique<Impl>())
{
  impl_->source = std::move(source);
  impl_->options = std::move(options);
  if (impl_->options.date)
  {
    impl_->set_date(*impl_->options.date);
  }
}

NmeaReader::~NmeaReader() = default;
NmeaReader::NmeaReader(NmeaReader&&) noexcept = default;
NmeaReader& NmeaReader::operator=(NmeaReader&&) noexcept = default;

std::vector<NmeaShot> NmeaReader::feed(std::string_view line)
{
  return impl_->feed(line);
}

std::vector<NmeaShot> NmeaReader::feed_data(std::string_view bytes)
{
  return impl_->feed_data(bytes);
}

std::vector<NmeaShot> NmeaReader::finish()
{
  std::vector<NmeaShot> out;
  if (!impl_->partial.empty())
  {
    const std::string last = std::move(impl_->partial);
    impl_->partial.clear();
    out = impl_->physical(last);
  }
  Impl::append(out, impl_->settle(true));
  return out;
}

void NmeaReader::set_date(std::chrono::year_month_day date)
{
  impl_->set_date(date);
}

const NmeaCounts& NmeaReader::counts() const noexcept
{
  return impl_->counts;
}

NmeaHealth NmeaReader::health() const
{
  const Impl& m = *impl_;
  NmeaHealth h;
  h.gga_quality = m.gga_quality;
  h.satellites = m.satellites;
  h.hdop = m.hdop;
  h.fixes = m.fix_count;
  h.attitude_samples = m.attitude_count;
  h.fix_behind = m.clock - m.last_fix;
  h.attitude_behind = m.clock - m.last_attitude;
  h.waiting = m.pending.size();
  h.dated = m.epoch.has_value();
  h.date_given = m.epoch_given;
  return h;
}

std::string_view gga_quality_name(int quality)
{
  switch (quality)
  {
  case 0:
    return "no fix";
  case 1:
    return "GPS";
  case 2:
    return "DGPS";
  case 3:
    return "PPS";
  case 4:
    return "RTK fixed";
  case 5:
    return "RTK float";
  case 6:
    return "dead reckoning";
  case 7:
    return "manual input";
  case 8:
    return "simulator";
  default:
    return "unknown";
  }
}

const std::vector<NmeaIssue>& NmeaReader::issues() const noexcept
{
  return impl_->issues;
}

const std::vector<std::string>& NmeaReader::notes() const noexcept
{
  return impl_->notes;
}

std::vector<std::string> nmea_summary(const NmeaCounts& counts, std::string_view source)
{
  std::vector<std::string> out;
  for (const auto& [type, n] : counts.unknown_types)
  {
    out.push_back(fmt::format("{}: {} {} sentence{} not used (well-formed; tnav reads GGA, RMC, GST, HDT, THS, "
                              "PASHR, PLTIT,HV, PTNAV,TGT)",
      source, n, type, n == 1 ? "" : "s"));
  }
  if (counts.noise > 0)
  {
    out.push_back(fmt::format("{}: {} line{} held bytes outside any sentence (binary data or text), skipped; the "
                              "first is line {}",
      source, counts.noise, counts.noise == 1 ? "" : "s", counts.first_noise_line));
  }
  if (!counts.gpsd_unused.empty())
  {
    std::string classes;
    for (const auto& [cls, n] : counts.gpsd_unused)
    {
      classes += fmt::format("{}{} {}", classes.empty() ? "" : ", ", n, cls);
    }
    out.push_back(fmt::format("{}: gpsd reports not used: {} (tnav reads TPV, ATT, SKY and GST)", source, classes));
  }
  if (counts.gpsd_carried > 0)
  {
    out.push_back(fmt::format("{}: {} GGA, RMC, GST, HDT or THS sentence{} passed through by gpsd not read again "
                              "(its TPV, GST and ATT reports carry them)",
      source, counts.gpsd_carried, counts.gpsd_carried == 1 ? "" : "s"));
  }
  if (counts.refused_fixes > 0)
  {
    out.push_back(fmt::format("{}: {} GGA not used as fixes (quality 0 no fix, 7 manual, 8 simulator, 6 dead "
                              "reckoning if refused, or an empty separation without the geoid model)",
      source, counts.refused_fixes));
  }
  return out;
}

std::chrono::year_month_day parse_date(std::string_view text, std::string_view what)
{
  const auto digits = [&](std::size_t from, std::size_t n) {
    int v = 0;
    for (std::size_t i = from; i < from + n; ++i)
    {
      if (text[i] < '0' || text[i] > '9')
      {
        return -1;
      }
      v = v * 10 + (text[i] - '0');
    }
    return v;
  };
  if (text.size() == 10 && text[4] == '-' && text[7] == '-')
  {
    const int y = digits(0, 4);
    const int m = digits(5, 2);
    const int d = digits(8, 2);
    if (y >= 0 && m >= 0 && d >= 0)
    {
      const std::chrono::year_month_day ymd{
        std::chrono::year{y}, std::chrono::month{static_cast<unsigned>(m)}, std::chrono::day{static_cast<unsigned>(d)}};
      if (ymd.ok())
      {
        return ymd;
      }
    }
  }
  throw ParseError(fmt::format("{}: {} is not a date (expected YYYY-MM-DD, e.g. 2026-12-14)", what, quote(text)));
}

std::vector<Sighting> NmeaLog::sightings() const
{
  std::vector<Sighting> out;
  out.reserve(shots.size());
  for (const NmeaShot& s : shots)
  {
    out.push_back(s.sighting);
  }
  return out;
}

NmeaLog read_nmea_log(std::istream& in, std::string_view source, const NmeaOptions& options)
{
  NmeaReader reader{std::string(source), options};
  NmeaLog log;
  std::vector<char> buffer(1 << 16);
  while (in)
  {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n == 0)
    {
      break;
    }
    for (NmeaShot& s : reader.feed_data(std::string_view(buffer.data(), n)))
    {
      log.shots.push_back(std::move(s));
    }
  }
  for (NmeaShot& s : reader.finish())
  {
    log.shots.push_back(std::move(s));
  }
  log.issues = reader.issues();
  log.notes = reader.notes();
  log.counts = reader.counts();
  return log;
}

NmeaLog read_nmea_log(const std::filesystem::path& file, const NmeaOptions& options)
{
  std::ifstream in(file, std::ios::binary);
  if (!in)
  {
    throw Error(fmt::format("{}: cannot open the file for reading", file.string()));
  }
  return read_nmea_log(in, file.string(), options);
}

ObservationFormat detect_observation_format(std::istream& in)
{
  constexpr std::size_t kLook = 64 * 1024;
  const auto start = in.tellg();
  std::string head(kLook, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  in.clear();
  in.seekg(start);
  std::string_view rest = head;
  if (rest.starts_with("\xEF\xBB\xBF"))
  {
    rest.remove_prefix(3);
  }
  // The first non-empty, non-comment line.
  while (!rest.empty())
  {
    const std::size_t end = rest.find_first_of("\r\n");
    const std::string_view line = trim(rest.substr(0, end));
    if (!line.empty() && line.front() != '#')
    {
      if (line.front() == '$' || line.front() == '!')
      {
        return ObservationFormat::nmea;
      }
      break;
    }
    if (end == std::string_view::npos)
    {
      break;
    }
    rest.remove_prefix(end + 1);
  }
  // Anywhere in the first bytes: a sentence whose checksum holds, which a CSV never has.
  std::string_view all = head;
  while (!all.empty())
  {
    const std::size_t end = all.find_first_of("\r\n");
    for (const Piece& piece : frame_line(all.substr(0, end)).pieces)
    {
      if (piece.kind == Piece::Kind::sentence)
      {
        return ObservationFormat::nmea;
      }
    }
    if (end == std::string_view::npos)
    {
      break;
    }
    all.remove_prefix(end + 1);
  }
  return ObservationFormat::csv;
}

} // namespace tnav
