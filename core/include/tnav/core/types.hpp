#pragma once
/// @file
/// The small value types every library of tnav passes around. Units: degrees and metres at every
/// interface; names carry the frame (`ecef`, `enu`, `geodetic`) where it matters.

#include <Eigen/Core>

namespace tnav
{

/// A vector of three metres in a named frame. The frame is carried by the name of the variable or
/// member (`ecef`, `enu`), never by the type.
using Vector3 = Eigen::Vector3d;
/// A 3x3 matrix (a rotation or a covariance) in a named frame.
using Matrix3 = Eigen::Matrix3d;

/// A WGS84 geodetic position.
struct Geodetic
{
  double lat = 0; ///< latitude (degrees), [-90, 90]
  double lon = 0; ///< longitude (degrees), any value; outputs are in [-180, 180)
  double h = 0;   ///< height above the WGS84 ellipsoid (metres)

  friend bool operator==(const Geodetic&, const Geodetic&) = default;
};

/// The attitude of the observer's boresight (the laser's body y axis).
struct Attitude
{
  double heading = 0; ///< azimuth of the boresight, clockwise from true north (degrees)
  double pitch = 0;   ///< elevation above the local horizontal plane, positive up (degrees), [-90, 90]
  double roll = 0;    ///< rotation about the boresight (degrees); stored, unused by positioning

  friend bool operator==(const Attitude&, const Attitude&) = default;
};

/// One laser shot: where the observer was, where it looked, and the range it measured.
struct Observation
{
  double time = 0;   ///< seconds since an epoch the caller chooses (UTC)
  Geodetic observer; ///< the GNSS/INS position of the observer
  Attitude attitude; ///< the GNSS/INS attitude of the boresight
  double range = 0;  ///< laser slant range along the boresight (metres), > 0

  friend bool operator==(const Observation&, const Observation&) = default;
};

/// The position of a target computed from one observation.
struct TargetFix
{
  Geodetic geodetic;           ///< WGS84 position of the target
  Vector3 ecef = Vector3::Zero(); ///< Earth-centred Earth-fixed position (metres)
  Vector3 enu = Vector3::Zero();  ///< east, north, up of the target from the observer (metres)
};

} // namespace tnav
