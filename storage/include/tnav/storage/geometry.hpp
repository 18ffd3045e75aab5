#pragma once
/// @file
/// GeoPackage geometry blobs (GeoPackage 1.3 Req 19): the `GP` header, an optional envelope and
/// ISO WKB.

#include <tnav/core/types.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace tnav::storage
{

/// The 37-byte blob of a PointZ (ISO WKB type 1001) with no envelope, as GDAL writes points:
/// `GP`, version 0, flags 0x01 (little-endian, no envelope), srs_id, then x = lon, y = lat, z = h.
[[nodiscard]] std::array<std::uint8_t, 37> point_z_blob(const Geodetic& position, std::int32_t srs_id = 4979);

/// What the SQL functions need from a blob: emptiness, the srs_id and the bounds.
/// A GeoPackage geometry blob of a WKB LineStringZ (ISO type 1002) through `points`, with an XYZ
/// envelope (so that GDAL's R-tree triggers bound it without parsing the body).
[[nodiscard]] std::vector<std::uint8_t> line_string_z_blob(std::span<const Geodetic> points, std::int32_t srs_id = 4979);

struct GeometryEnvelope
{
  std::int32_t srs_id = 0;
  std::uint32_t wkb_type = 0; ///< ISO type without the 1000/2000/3000 dimension offset (1 = point)
  bool empty = false;
  double min_x = 0;
  double max_x = 0;
  double min_y = 0;
  double max_y = 0;
  std::optional<double> min_z;
  std::optional<double> max_z;
};

/// Parses a blob's header and envelope; a blob without an envelope must be a point (any dimension,
/// either byte order), whose coordinates give the bounds. nullopt for anything that is not a valid
/// GeoPackage blob, or a non-point without an envelope.
[[nodiscard]] std::optional<GeometryEnvelope> read_envelope(std::span<const std::uint8_t> blob);

/// The point of a PointZ blob (x = lon, y = lat, z = h), or nullopt.
[[nodiscard]] std::optional<Geodetic> read_point_z(std::span<const std::uint8_t> blob);

} // namespace tnav::storage
