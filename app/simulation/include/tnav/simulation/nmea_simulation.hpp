#pragma once
/// @file
/// A simulated survey as the devices would stream it (nmea.hpp): a GNSS/INS on a tripod near the
/// paper's 45 N 126 E and a TruPulse laser, with realistic noise, a reference shot, static targets,
/// a moving target, and a few corrupt lines. `resources/sample-survey.nmea` is its output for the
/// default options (`tnav simulate-log --out DIR`).
///
/// What is simulated (seconds from the start, 10 Hz epochs):
/// - GGA, RMC and GST at 1 Hz; PASHR at 10 Hz; HDT at 1 Hz. The GNSS reports the true position
///   plus a constant offset (0.2 m east and north, the paper's) and 2 cm of white noise, a geoid
///   separation of 9.8 m and GST 1-sigma of 0.3 m horizontal and 0.6 m vertical. The INS reports
///   the true boresight heading + 0.2 deg and pitch + 0.1 deg (the paper's) plus white noise of
///   0.05 deg, and 1-sigma of 0.2 deg heading and 0.1 deg pitch.
/// - The laser measures from the true observer to the true target: its azimuth reads 0.2 deg high
///   and its inclination 0.1 deg high (the same attitude error as the INS: the paper's, what a
///   calibration removes), plus white noise of 0.3 deg and 0.1 deg; its distances carry 0.15 % of
///   range of white noise. A few shots come in feet,
///   some with the TruPulse 360's comma before the checksum, some with an empty azimuth (the INS
///   heading then counts), one during an INS outage (rejected).
/// - Corrupt lines: a GGA with a bad checksum, a PASHR cut short by the line, a GSV (not read),
///   line noise.

#include <tnav/core/paper.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tnav
{

struct NmeaSimulationOptions
{
  std::uint64_t seed = 1;
  Geodetic observer = paper::observer; ///< the true observer position
  double start = 1797242400.0;         ///< 2026-12-14T10:00:00Z, seconds since 1970
};

/// The truth of one simulated shot, in the order the shots appear in the log.
struct SimulatedShot
{
  std::string name;
  SightingKind kind = SightingKind::target;
  double time = 0;        ///< seconds since 1970
  Geodetic target;        ///< where the shot truly hit
  bool rejected = false;  ///< the reader must reject it (no attitude)
};

struct NmeaSimulation
{
  std::string log;                   ///< the stream, lines ending in CR LF as devices send them
  std::vector<SimulatedShot> shots;  ///< the truth of every shot
  ReferencePoint reference;          ///< the reference point sighted (REF1)
  std::size_t corrupt_lines = 0;     ///< lines the reader must report
};

[[nodiscard]] NmeaSimulation simulate_nmea_log(const NmeaSimulationOptions& options = {});

} // namespace tnav
