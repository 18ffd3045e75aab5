#include <tnav/core/geodesy.hpp>
#include <tnav/core/io/nmea.hpp>
#include <tnav/core/paper.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/simulation/nmea_simulation.hpp>

#include <GeographicLib/Math.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <map>
#include <random>

namespace tnav
{
namespace
{

using GeographicLib::Math;

/// What the surveyor does at one instant.
struct Plan
{
  std::string name;
  SightingKind kind = SightingKind::target;
  bool named = true;          ///< sends a PTNAV before the shot
  bool feet = false;          ///< distances in feet
  bool trailing_comma = false;
  bool empty_azimuth = false;
};

/// The moving target ("truck") in the observer's ENU frame, from t = 40 s to 80 s: 8 m/s east for
/// 15 s, a right turn of 90 deg over 10 s, 8 s south, a stop in 4 s, then still.
Vector3 truck_position(double t)
{
  Vector3 p(-200, 450, -3);
  double course = 90;
  double speed = 8;
  constexpr double dt = 0.001;
  for (double s = 40; s < t - dt / 2; s += dt)
  {
    if (s >= 55 && s < 65)
    {
      course += 9 * dt;
    }
    if (s >= 73 && s < 77)
    {
      speed = std::max(0.0, speed - 2 * dt);
    }
    double sn = 0;
    double cs = 0;
    Math::sincosd(course, sn, cs);
    p += speed * dt * Vector3(sn, cs, 0);
  }
  return p;
}

std::string dm(double deg, bool latitude)
{
  const double a = std::abs(deg);
  double d = std::floor(a);
  double m = (a - d) * 60;
  if (std::round(m * 1e7) >= 60e7)
  {
    d += 1;
    m = 0;
  }
  const char hemisphere = latitude ? (deg < 0 ? 'S' : 'N') : (deg < 0 ? 'W' : 'E');
  return latitude ? fmt::format("{:02.0f}{:010.7f},{}", d, m, hemisphere)
                  : fmt::format("{:03.0f}{:010.7f},{}", d, m, hemisphere);
}

std::string hms(double seconds)
{
  const double tod = std::fmod(seconds, 86400.0);
  const auto cs = static_cast<long long>(std::llround(tod * 100));
  return fmt::format("{:02}{:02}{:02}.{:02}", cs / 360000, cs / 6000 % 60, cs / 100 % 60, cs % 100);
}

std::string ddmmyy(double seconds)
{
  const auto days = static_cast<long long>(std::floor(seconds / 86400));
  const std::chrono::year_month_day d{std::chrono::sys_days{std::chrono::days{days}}};
  return fmt::format("{:02}{:02}{:02}", static_cast<unsigned>(d.day()), static_cast<unsigned>(d.month()),
    static_cast<int>(d.year()) % 100);
}

} // namespace

NmeaSimulation simulate_nmea_log(const NmeaSimulationOptions& options)
{
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> z;
  const LocalFrame frame(options.observer);
  constexpr double kGeoid = 9.8;

  // The static scene, ENU metres from the observer.
  const auto polar = [](double bearing, double elevation, double range) {
    double sb = 0, cb = 0, se = 0, ce = 0;
    Math::sincosd(bearing, sb, cb);
    Math::sincosd(elevation, se, ce);
    return Vector3(range * ce * sb, range * ce * cb, range * se);
  };
  std::map<std::string, Vector3> scene{
    {"REF1", polar(10, 1, 400)},
    {"mast", polar(35, 2.5, 820)},
    {"gate", polar(75, -0.6, 240)},
    {"barn", polar(120, 0.2, 560)},
    {"bridge", polar(160, -1.2, 690)},
    {"tower", polar(205, 3.1, 950)},
    {"T1", polar(250, 0.4, 310)},
    {"T2", polar(300, -0.3, 470)},
    {"silo", polar(330, 0.8, 600)},
  };

  // The plan, in tenths of a second.
  std::map<int, Plan> plan;
  plan[50] = {"REF1", SightingKind::reference};
  plan[100] = {"mast"};
  plan[140] = {"gate"};
  plan[180] = {"barn"};
  plan[220] = {"bridge", SightingKind::target, true, true};
  plan[260] = {"tower", SightingKind::target, true, false, true};
  plan[300] = {"T1", SightingKind::target, false};
  plan[340] = {"T2", SightingKind::target, false, false, false, true};
  for (int k = 0; k <= 40; ++k)
  {
    Plan p{"truck"};
    p.named = k == 0;
    p.trailing_comma = k % 5 == 2;
    p.empty_azimuth = k % 7 == 3;
    p.feet = k % 11 == 6;
    plan[400 + 10 * k] = p;
  }
  plan[860] = {"silo", SightingKind::target, true, false, false, true};
  const auto outage = [](int k) { return k >= 850 && k < 880; };

  const auto target_at = [&](const std::string& name, double t) {
    return name == "truck" ? truck_position(t) : scene.at(name);
  };
  // Where the boresight points at tenth k: at the next planned shot's target.
  const auto aim = [&](int k) {
    auto it = plan.lower_bound(k);
    if (it == plan.end())
    {
      --it;
    }
    return target_at(it->second.name, std::max(k, it->first) / 10.0);
  };

  NmeaSimulation sim;
  sim.reference = ReferencePoint{"REF1", frame.geodetic(scene.at("REF1")), paper::reference_sigma_m};
  std::string& out = sim.log;
  const auto emit = [&](const std::string& body) { out += nmea_sentence(body) + "\r\n"; };
  out += "# tnav simulated survey: GNSS/INS near 45 N 126 E and a TruPulse laser (tnav simulate-log)\r\n";
  out += "# sentences: GGA RMC GST HDT PASHR PLTIT,HV PTNAV,TGT; see README.md, \"Device streams\"\r\n";
  bool named_prefix_cleared = false;
  for (int k = 0; k <= 900; ++k)
  {
    const double t = k / 10.0;
    const double abs_time = options.start + t;
    const std::string time = hms(abs_time);
    if (k % 10 == 0)
    {
      const Vector3 gnss_enu =
        Vector3(paper::position_error_m, paper::position_error_m, 0) + 0.02 * Vector3(z(rng), z(rng), z(rng));
      const Geodetic fix = frame.geodetic(gnss_enu);
      const std::string gga = fmt::format("GPGGA,{},{},{},4,14,0.8,{:.3f},M,{:.3f},M,1.0,0001", time,
        dm(fix.lat, true), dm(fix.lon, false), fix.h - kGeoid, kGeoid);
      if (k == 120)
      {
        std::string bad = nmea_sentence(gga);
        bad.back() = bad.back() == '0' ? '1' : '0';
        out += bad + "\r\n";
        ++sim.corrupt_lines;
      }
      else
      {
        emit(gga);
      }
      emit(fmt::format("GPRMC,{},A,{},{},0.00,0.00,{},,,D", time, dm(fix.lat, true), dm(fix.lon, false),
        ddmmyy(abs_time)));
      emit(fmt::format("GPGST,{},0.6,0.35,0.28,12.5,0.30,0.30,0.60", time));
      if (k == 30)
      {
        emit("GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00");
        ++sim.corrupt_lines;
      }
    }
    const Vector3 look = aim(k);
    const double true_heading = Math::atan2d(look.x(), look.y());
    const double true_pitch = Math::atan2d(look.z(), std::hypot(look.x(), look.y()));
    if (!outage(k))
    {
      double heading = true_heading + paper::heading_error_deg + 0.05 * z(rng);
      heading = std::fmod(heading + 360, 360);
      const double pitch = true_pitch + paper::pitch_error_deg + 0.05 * z(rng);
      const double roll = 0.3 + 0.05 * z(rng);
      const std::string pashr =
        fmt::format("PASHR,{},{:06.2f},T,{:+.2f},{:+.2f},+0.00,0.100,0.100,0.200,2,1", time, heading, roll, pitch);
      if (k == 203)
      {
        out += "$" + pashr.substr(0, 24) + "\r\n"; // the line was cut: no checksum
        ++sim.corrupt_lines;
      }
      else
      {
        emit(pashr);
      }
      if (k % 10 == 5)
      {
        emit(fmt::format("GPHDT,{:.2f},T", heading));
      }
    }
    if (k == 505)
    {
      out += "~~\x7f%K#@!~\r\n"; // line noise
      ++sim.corrupt_lines;
    }
    const auto p = plan.find(k);
    if (p == plan.end())
    {
      continue;
    }
    const Plan& shot = p->second;
    if (shot.named)
    {
      emit(fmt::format("PTNAV,TGT,{},{}", shot.name, to_string(shot.kind)));
    }
    else if (!named_prefix_cleared)
    {
      emit("PTNAV,TGT,,");
      named_prefix_cleared = true;
    }
    const Vector3 target = target_at(shot.name, t);
    const double range = target.norm();
    const double azimuth =
      std::fmod(Math::atan2d(target.x(), target.y()) + paper::heading_error_deg + 0.3 * z(rng) + 360, 360);
    const double inclination =
      Math::atan2d(target.z(), std::hypot(target.x(), target.y())) + paper::pitch_error_deg + 0.1 * z(rng);
    const double slope = range * (1 + paper::range_scale_error * z(rng));
    const double horizontal = slope * Math::cosd(inclination);
    const double unit = shot.feet ? 0.3048 : 1.0;
    const char* u = shot.feet ? "F" : "M";
    const std::string az = shot.empty_azimuth ? std::string() : fmt::format("{:.2f}", azimuth);
    emit(fmt::format("PLTIT,HV,{:.2f},{},{},D,{:.2f},D,{:.2f},{}{}", horizontal / unit, u, az, inclination,
      slope / unit, u, shot.trailing_comma ? "," : ""));
    sim.shots.push_back({shot.name, shot.kind, options.start + t, frame.geodetic(target), outage(k)});
  }
  return sim;
}

} // namespace tnav
