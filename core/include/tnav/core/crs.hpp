#pragma once
/// @file
/// A coordinate reference system given by any PROJ string (`EPSG:32652+5773`, WKT, PROJJSON, a
/// `+proj=` string), what it is, and the transformation between WGS84 (EPSG:4979: latitude,
/// longitude, ellipsoidal height) and it. Coordinates in the CRS are in its own axis order and
/// units, as it defines them. No PROJ type appears here (docs/developer-guide.md, "Coordinate
/// reference systems").

#include <tnav/core/types.hpp>

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tnav
{

/// One axis of a CRS, as PROJ describes it.
struct CrsAxis
{
  std::string name;         ///< e.g. "Easting", "Geodetic latitude", "Gravity-related height"
  std::string abbreviation; ///< e.g. "E", "Lat", "H"
  std::string direction;    ///< e.g. "east", "north", "up"
  std::string unit;         ///< e.g. "metre", "degree", "US survey foot"
};

/// Where a CRS may be used: a name and a bounding box in degrees (west may exceed east across the
/// antimeridian).
struct CrsArea
{
  std::string name;
  double west = -180;
  double south = -90;
  double east = 180;
  double north = 90;
};

class Crs
{
public:
  /// How far outside its area of use a point is still accepted, in degrees of latitude and
  /// longitude: a UTM zone is routinely used a little beyond its edges.
  static constexpr double kAreaMarginDeg = 1.0;

  /// The CRS PROJ makes of `definition`. A tnav::Error when PROJ does not know it, when it is not
  /// a CRS, or when there is no transformation from WGS84 to it. When PROJ's only transformation
  /// is inexact (a "ballpark" one, because a grid it needs is not installed), `warning()` says so,
  /// or with `strict` the constructor throws that message.
  explicit Crs(const std::string& definition, bool strict = false);
  ~Crs();
  Crs(Crs&&) noexcept;
  Crs& operator=(Crs&&) noexcept;
  Crs(const Crs&) = delete;
  Crs& operator=(const Crs&) = delete;

  /// The definition as given (e.g. "EPSG:32652+5773").
  [[nodiscard]] const std::string& code() const;
  /// PROJ's name of the CRS, e.g. "WGS 84 / UTM zone 52N + EGM96 height".
  [[nodiscard]] const std::string& name() const;
  /// Its axes in its own order (two or three).
  [[nodiscard]] const std::vector<CrsAxis>& axes() const;
  /// The axis order for messages: "E (Easting, metre), N (Northing, metre), H (Gravity-related
  /// height, metre)".
  [[nodiscard]] std::string axis_order() const;
  /// The name of its vertical datum ("EGM96 geoid"), "ellipsoidal" for a geographic 3D or
  /// geocentric CRS, empty when it has no vertical part.
  [[nodiscard]] const std::string& vertical_datum() const;
  /// Whether it has a vertical part (a third axis).
  [[nodiscard]] bool has_vertical() const;
  /// What the third coordinate is, for messages: "height above the EGM96 geoid (metre)", or for
  /// a CRS without vertical part "the ellipsoidal height h (the CRS has no vertical part)".
  [[nodiscard]] std::string z_meaning() const;
  /// Its area of use, when PROJ knows one.
  [[nodiscard]] const std::optional<CrsArea>& area() const;
  /// The operation PROJ uses from WGS84 at the centre of the area of use, its name.
  [[nodiscard]] const std::string& operation() const;
  /// PROJ's stated accuracy of that operation in metres; empty when PROJ states none (a ballpark
  /// transformation, or a conversion only: then it is exact, see `exact()`).
  [[nodiscard]] std::optional<double> accuracy() const;
  /// False when the transformation is a ballpark one (inexact, accuracy unknown).
  [[nodiscard]] bool exact() const;
  /// The warning about an inexact transformation (empty when it is exact): what is missing, the
  /// accuracy the best transformation would have, what PROJ uses instead.
  [[nodiscard]] const std::string& warning() const;
  /// "WGS 84 / UTM zone 52N + EGM96 height (EPSG:32652+5773)".
  [[nodiscard]] std::string label() const;
  /// Its definition as WKT: ISO 19162:2019 (WKT2) with `wkt2 = true`, else GDAL's WKT1 (empty when
  /// PROJ cannot write it as WKT1), for a GeoPackage's gpkg_spatial_ref_sys.
  [[nodiscard]] std::string wkt(bool wkt2) const;
  /// Its own identifier, when PROJ knows one ({"EPSG", 32652}); none for a compound CRS built from
  /// two codes, WKT without an ID, or a `+proj=` string.
  [[nodiscard]] std::optional<std::pair<std::string, int>> identifier() const;

  /// The point in this CRS: (x, y, z) in its axis order and units (a 2D CRS gets the ellipsoidal
  /// height as z). A tnav::Error naming the area of use when the point lies outside it (by more
  /// than kAreaMarginDeg), or when PROJ cannot transform it.
  [[nodiscard]] Vector3 from_wgs84(const Geodetic& g) const;
  /// The WGS84 point of (x, y, z) in this CRS (axis order and units as the CRS defines them). A
  /// tnav::Error when PROJ cannot transform it or the result lies outside the area of use.
  [[nodiscard]] Geodetic to_wgs84(const Vector3& xyz) const;
  /// Empty when (lat, lon) lies in the area of use (with the margin), else the reason.
  [[nodiscard]] std::string outside_area(double lat, double lon) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace tnav
