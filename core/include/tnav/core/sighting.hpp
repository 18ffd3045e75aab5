#pragma once
/// @file
/// What a laser shot was aimed at and the points whose positions are known: the domain types that
/// the CSV and NMEA readers produce and every library passes around.

#include <tnav/core/paper.hpp>
#include <tnav/core/types.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tnav
{

/// What a laser shot was aimed at.
enum class SightingKind
{
  target,    ///< a point to position
  reference, ///< a point whose position is known, used for calibration
};

/// `"target"` or `"reference"`.
[[nodiscard]] std::string_view to_string(SightingKind kind);

/// Whether a named target stood still while it was shot.
enum class Motion
{
  static_target,
  moving,
};

/// `"static"` or `"moving"`.
[[nodiscard]] std::string_view to_string(Motion motion);
/// The motion named `"static"` or `"moving"`; nothing for any other text.
[[nodiscard]] std::optional<Motion> parse_motion(std::string_view text);

/// One row of an observation file: the shot, what it was aimed at, and where it came from.
struct Sighting
{
  Observation observation; ///< time in seconds since 1970-01-01T00:00:00Z (or the file's own epoch)
  SightingKind kind = SightingKind::target;
  std::string name;        ///< the target's or reference point's label
  std::size_t line = 0;    ///< 1-based line in the source file
  /// The target's motion as the user gave it (the `motion` column, PTNAV's motion field, `shoot
  /// --moving`); nothing: decided from its shots (named_target.hpp).
  std::optional<Motion> motion = std::nullopt;
  /// The observer set-up as the user labelled it (the `station` column); empty: found from the
  /// observer positions (a move of more than 5 m or a gap of more than 600 s begins a new one).
  std::string station = {};
};

/// A point whose WGS84 position is known in advance (surveyed).
struct ReferencePoint
{
  std::string name;
  Geodetic position;
  /// 1-sigma error of the known position (metres); the paper's 0.05 m when the file has no
  /// `sigma` column.
  double sigma = paper::reference_sigma_m;
};

} // namespace tnav
