#pragma once
/// @file
/// Map grid references of a position (UTM/UPS and MGRS, by GeographicLib), as surveyors and range
/// officers read them off maps.

#include <tnav/core/types.hpp>

#include <string>

namespace tnav
{

/// A position in the UTM or UPS grid and as an MGRS reference.
struct GridReference
{
  int zone = 0;          ///< UTM zone 1..60, or 0 for UPS (polar)
  bool north = true;     ///< northern hemisphere
  double easting = 0;    ///< metres
  double northing = 0;   ///< metres
  double convergence = 0; ///< meridian convergence (degrees): grid north is this far east of true north
  double scale = 1;      ///< point scale factor
  std::string mgrs;      ///< MGRS reference at 1 m precision (5 digits per axis)

  /// The zone in the usual form: "51N", "33S", or "UPS N" / "UPS S".
  [[nodiscard]] std::string zone_name() const;
};

/// The standard UTM/UPS zone of `position` and its MGRS reference.
/// Throws ParseError when the latitude is outside [-90, 90] or not finite.
[[nodiscard]] GridReference grid_reference(const Geodetic& position);

/// The same in the grid of `zone` and hemisphere (a UTM zone 1..60, or 0 for UPS), even outside
/// that zone's standard band (the MGRS reference stays the standard one): one grid for a whole session, that of its origin, so that eastings of
/// a survey across a zone boundary stay comparable. Throws Error when the point is too far from
/// the zone for its projection (GeographicLib allows some 9 degrees of longitude beyond it).
[[nodiscard]] GridReference grid_reference(const Geodetic& position, int zone, bool north);

} // namespace tnav
