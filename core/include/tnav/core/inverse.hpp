#pragma once
/// @file
/// Derived measures between two points (paper section 2.4, with its eq. 16 erratum fixed).

#include <tnav/core/types.hpp>

namespace tnav
{

/// What separates two points, seen from the first.
struct Inverse
{
  double slant_range = 0;       ///< straight-line (ECEF) distance (metres)
  double horizontal_range = 0;  ///< geodesic distance on the WGS84 ellipsoid between the footprints (metres)
  double height_difference = 0; ///< h_to - h_from, signed (metres)
  double azimuth = 0;   ///< of `to` from `from`, clockwise from true north, in `from`'s ENU frame (degrees), [0, 360)
  double elevation = 0; ///< of `to` above `from`'s local horizontal plane (degrees), [-90, 90]
};

/// The inverse problem between `from` and `to`. For coincident points the azimuth and elevation
/// are 0.
[[nodiscard]] Inverse inverse(const Geodetic& from, const Geodetic& to);

/// Azimuth [0, 360) and elevation [-90, 90] (degrees) of an ENU vector.
struct AzimuthElevation
{
  double azimuth = 0;
  double elevation = 0;
};
[[nodiscard]] AzimuthElevation azimuth_elevation(const Vector3& enu);

} // namespace tnav
