// The NMEA reader (tnav/core/io/nmea.hpp): the stream's clock and samples, the sentences it reads,
// the shots it settles, and the whole-stream helpers. The syntax of the fields is in nmea_fields.cpp.

#include <tnav/core/error.hpp>
#include <tnav/core/io/nmea.hpp>
#include <tnav/core/validate.hpp>
#include <tnav/core/positioning.hpp>

#include "nmea_fields.hpp"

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

struct FixSample
{
  double t;
  Geodetic position;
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
  return {0, lerp(a.position, b.position, f)};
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

  double clock = kNaN; ///< seconds since the first day of the stream, 00:00 UTC
  int day = 0;         ///< days since the stream's first day
  std::optional<double> epoch; ///< seconds since 1970 of the stream's first day, from RMC

  std::deque<FixSample> fixes;
  std::deque<SigmaSample> position_sigmas;
  std::deque<HeadingSample> headings;
  std::deque<TiltSample> tilts;
  std::deque<AttitudeSigmaSample> attitude_sigmas;
  std::deque<PendingShot> pending;

  std::string name;
  SightingKind kind = SightingKind::target;
  std::size_t numbered = 0;

  std::size_t line = 0;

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
      break;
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

  std::optional<NmeaShot> resolve(const PendingShot& s)
  {
    const auto reject = [&](const std::string& why) {
      issue(NmeaIssueKind::rejected, s.line, fmt::format("shot of '{}' rejected: {}", s.name, why));
      return std::nullopt;
    };
    if (!epoch)
    {
      return reject("no date yet (the date comes from an RMC sentence)");
    }
    std::string why;
    const auto fix = sample_at(fixes, s.t, options.max_fix_gap, options.max_fix_age, "GNSS fix (GGA)", why);
    if (!fix)
    {
      return reject(why);
    }
    Attitude attitude;
    attitude.heading = s.azimuth;
    attitude.pitch = s.inclination;
    if (needs_ins_heading(s))
    {
      const auto h = sample_at(headings, s.t, options.max_attitude_gap, options.max_attitude_age,
        "INS heading (PASHR or HDT)", why);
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

  std::vector<NmeaShot> feed(std::string_view raw)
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
    try
    {
      sentence(text);
      ++counts.sentences;
    }
    catch (const FieldError& e)
    {
      issue(e.kind, line, e.message);
    }
    return settle(false);
  }

  void sentence(std::string_view text)
  {
    if (text.front() != '$')
    {
      fail(fmt::format("{} is not an NMEA sentence (expected $...*HH)", quote(text)));
    }
    const std::size_t star = text.rfind('*');
    if (star == std::string_view::npos)
    {
      fail(fmt::format("{} has no checksum (expected *HH at the end)", quote(text)), NmeaIssueKind::bad_checksum);
    }
    const std::string_view body = text.substr(1, star - 1);
    const std::string_view given = text.substr(star + 1);
    unsigned value = 0;
    const auto [ptr, ec] = std::from_chars(given.data(), given.data() + given.size(), value, 16);
    if (given.size() != 2 || ec != std::errc{} || ptr != given.data() + given.size())
    {
      fail(fmt::format("checksum {} is not two hexadecimal digits", quote(given)), NmeaIssueKind::bad_checksum);
    }
    if (value != nmea_checksum(body))
    {
      fail(fmt::format("checksum {} does not match the sentence (computed {:02X})", quote(given), nmea_checksum(body)),
        NmeaIssueKind::bad_checksum);
    }
    std::vector<std::string_view> f = split(body);
    const std::string_view address = f[0];
    const bool talker = address.size() == 5 && std::all_of(address.begin(), address.end(), [](char c) {
      return c >= 'A' && c <= 'Z';
    }) && address[0] != 'P';
    const std::string_view type = talker ? address.substr(2) : address;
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
    else if (address == "PASHR")
    {
      pashr(f);
    }
    else if (address == "PLTIT")
    {
      pltit(f);
    }
    else if (address == "PTNAV")
    {
      ptnav(f);
    }
    else
    {
      fail(fmt::format("{} is not a sentence tnav reads (GGA, RMC, GST, HDT, PASHR, PLTIT, PTNAV)", quote(address)),
        NmeaIssueKind::unknown);
    }
  }

  static void need(const std::vector<std::string_view>& f, std::size_t count, std::string_view sentence)
  {
    if (f.size() < count)
    {
      fail(fmt::format("{} has {} fields (expected at least {})", sentence, f.size() - 1, count - 1));
    }
  }

  void gga(const std::vector<std::string_view>& f)
  {
    need(f, 13, "GGA");
    const double tod = time_of_day(f[1], "GGA");
    const double quality = required_number(f[6], "GGA", "fix quality");
    if (quality == 0)
    {
      stream_time(tod);
      return; // no fix: nothing to position from, and nothing wrong with the sentence
    }
    const double lat = angle_dm(f[2], f[3], "GGA", true);
    const double lon = angle_dm(f[4], f[5], "GGA", false);
    const double altitude = required_number(f[9], "GGA", "altitude");
    if (f[10] != "M" || (!f[11].empty() && f[12] != "M"))
    {
      fail("GGA altitude and geoid separation units: expected M");
    }
    const double separation = number(f[11], "GGA", "geoid separation");
    if (std::isnan(separation))
    {
      fail("GGA geoid separation: empty (expected metres; the ellipsoidal height is altitude + separation)");
    }
    const double t = stream_time(tod);
    insert_sorted(fixes, FixSample{t, Geodetic{lat, lon, altitude + separation}}, clock);
  }

  void rmc(const std::vector<std::string_view>& f)
  {
    need(f, 10, "RMC");
    const double tod = time_of_day(f[1], "RMC");
    const std::string_view date = f[9];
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
    if (f[2] != "A" && f[2] != "V")
    {
      fail(fmt::format("RMC status: {} (expected A or V)", quote(f[2])));
    }
    const double t = stream_time(tod);
    if (f[2] == "A")
    {
      const double days = static_cast<double>(std::chrono::sys_days{ymd}.time_since_epoch().count());
      epoch = days * 86400.0 + tod - t;
    }
  }

  void gst(const std::vector<std::string_view>& f)
  {
    need(f, 9, "GST");
    const double tod = time_of_day(f[1], "GST");
    const double lat = sigma_field(f[6], "GST", "latitude 1-sigma");
    const double lon = sigma_field(f[7], "GST", "longitude 1-sigma");
    const double alt = sigma_field(f[8], "GST", "altitude 1-sigma");
    const double t = stream_time(tod);
    insert_sorted(position_sigmas, SigmaSample{t, lon, lat, alt}, clock);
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
    if (std::isnan(clock))
    {
      fail("HDT before any time-stamped sentence: its time is unknown");
    }
    insert_sorted(headings, HeadingSample{clock, h}, clock);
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
    insert_sorted(attitude_sigmas, AttitudeSigmaSample{t, sigma_heading, sigma_pitch}, clock);
  }

  void pltit(std::vector<std::string_view> f)
  {
    if (f.size() < 2 || f[1] != "HV")
    {
      fail(fmt::format("PLTIT,{} is not a message tnav reads (expected PLTIT,HV)", f.size() < 2 ? "" : f[1]),
        NmeaIssueKind::unknown);
    }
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
    }
    pending.push_back(std::move(s));
  }

  void ptnav(const std::vector<std::string_view>& f)
  {
    if (f.size() < 2 || f[1] != "TGT")
    {
      fail(fmt::format("PTNAV,{} is not a message tnav reads (expected PTNAV,TGT)", f.size() < 2 ? "" : f[1]),
        NmeaIssueKind::unknown);
    }
    need(f, 3, "PTNAV,TGT");
    if (f.size() > 4)
    {
      fail(fmt::format("PTNAV,TGT has {} fields (expected NAME and KIND)", f.size() - 2));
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
    name = std::string(n);
    kind = parsed;
  }
};

NmeaReader::NmeaReader(std::string source, NmeaOptions options) : impl_(std::make_unique<Impl>())
{
  impl_->source = std::move(source);
  impl_->options = std::move(options);
}

NmeaReader::~NmeaReader() = default;
NmeaReader::NmeaReader(NmeaReader&&) noexcept = default;
NmeaReader& NmeaReader::operator=(NmeaReader&&) noexcept = default;

std::vector<NmeaShot> NmeaReader::feed(std::string_view line)
{
  return impl_->feed(line);
}

std::vector<NmeaShot> NmeaReader::finish()
{
  return impl_->settle(true);
}

const NmeaCounts& NmeaReader::counts() const noexcept
{
  return impl_->counts;
}

const std::vector<NmeaIssue>& NmeaReader::issues() const noexcept
{
  return impl_->issues;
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
  std::string line;
  while (std::getline(in, line))
  {
    for (NmeaShot& s : reader.feed(line))
    {
      log.shots.push_back(std::move(s));
    }
  }
  for (NmeaShot& s : reader.finish())
  {
    log.shots.push_back(std::move(s));
  }
  log.issues = reader.issues();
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
  const auto start = in.tellg();
  ObservationFormat format = ObservationFormat::csv;
  std::string line;
  bool first = true;
  while (std::getline(in, line))
  {
    std::string_view s = trim(line);
    if (first && s.starts_with("\xEF\xBB\xBF"))
    {
      s.remove_prefix(3);
    }
    first = false;
    if (s.empty() || s.front() == '#')
    {
      continue;
    }
    format = s.front() == '$' ? ObservationFormat::nmea : ObservationFormat::csv;
    break;
  }
  in.clear();
  in.seekg(start);
  return format;
}

} // namespace tnav
