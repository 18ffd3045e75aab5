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

/// The grid of a whole session that has no coordinate reference system of its own: the standard
/// UTM zone (UPS beyond 84 N and 80 S) of its origin, the first observer position, kept for every
/// point of the session so that no zone changes inside one survey. The one rule every front-end
/// takes it from (targets, the survey shell, exports, the report, the viewer).
struct SessionGrid
{
  int zone = 0;      ///< UTM zone 1..60, or 0 for UPS
  bool north = true; ///< hemisphere
  /// "52N", "UPS N" (GridReference::zone_name).
  [[nodiscard]] std::string zone_name() const;
  /// The grid with heights above the EGM96 geoid, as a PROJ code: "EPSG:32652+5773" (326ZZ north,
  /// 327ZZ south; UPS EPSG:5041 or 5042, the (E,N) ones).
  [[nodiscard]] std::string crs_code() const;
};
/// The SessionGrid of a session whose origin is `origin`. Throws ParseError for a latitude
/// outside [-90, 90] or a non-finite input.
[[nodiscard]] SessionGrid session_grid(const Geodetic& origin);

} // namespace tnav
