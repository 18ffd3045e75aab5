#pragma once
/// @file
/// WGS84 conversions and the local East-North-Up frame, on GeographicLib.

#include <tnav/core/types.hpp>

#include <memory>

namespace tnav
{

/// Earth-centred Earth-fixed coordinates (metres) of a geodetic position. Exact (closed form).
[[nodiscard]] Vector3 to_ecef(const Geodetic& geodetic);

/// Geodetic position of an ECEF point (metres), by GeographicLib's exact `Geocentric::Reverse`.
/// The longitude of the result is in [-180, 180).
[[nodiscard]] Geodetic to_geodetic(const Vector3& ecef);

/// The rotation that takes ENU components at `origin` to ECEF components: its columns are the
/// unit east, north and up vectors at `origin` expressed in ECEF.
[[nodiscard]] Matrix3 enu_to_ecef_rotation(const Geodetic& origin);

/// A local East-North-Up frame at a point: the tangent plane to the WGS84 ellipsoid, up along the
/// ellipsoid normal. Built once, used through const methods; cheap to copy.
class LocalFrame
{
public:
  /// The frame at `origin`. Throws nothing; a NaN origin gives NaN results.
  explicit LocalFrame(const Geodetic& origin);

  [[nodiscard]] const Geodetic& origin() const noexcept { return origin_; }
  [[nodiscard]] const Vector3& origin_ecef() const noexcept { return origin_ecef_; }
  /// ENU-to-ECEF rotation at the origin (columns east, north, up).
  [[nodiscard]] const Matrix3& rotation() const noexcept { return rotation_; }

  /// ENU position (metres) of a geodetic point.
  [[nodiscard]] Vector3 enu(const Geodetic& point) const;
  /// ENU position (metres) of an ECEF point.
  [[nodiscard]] Vector3 enu_from_ecef(const Vector3& ecef) const;
  /// ECEF position (metres) of an ENU point.
  [[nodiscard]] Vector3 ecef_from_enu(const Vector3& enu) const;
  /// Geodetic position of an ENU point.
  [[nodiscard]] Geodetic geodetic(const Vector3& enu) const;

  /// ECEF components of an ENU direction (a rotation, no translation).
  [[nodiscard]] Vector3 rotate_to_ecef(const Vector3& enu) const { return rotation_ * enu; }
  /// ENU components of an ECEF direction (a rotation, no translation).
  [[nodiscard]] Vector3 rotate_to_enu(const Vector3& ecef) const
  {
    return rotation_.transpose() * ecef;
  }

private:
  Geodetic origin_;
  Vector3 origin_ecef_;
  Matrix3 rotation_;
};

} // namespace tnav
