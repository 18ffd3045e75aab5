#pragma once
/// @file
/// Exports of target features: a CSV point table, RFC 7946 GeoJSON, KML and Cursor-on-Target.

#include <tnav/storage/project.hpp>

#include <iosfwd>
#include <span>
#include <string_view>

namespace tnav::storage
{

enum class ExportFormat
{
  csv,
  geojson,
  kml,
  cot,
};

/// `csv`, `geojson`, `kml` or `cot`; nullopt otherwise.
[[nodiscard]] std::optional<ExportFormat> export_format(std::string_view name);

/// CSV with a header row `name,session,time,lat,lon,h,e,n,u,ce90,le90,sep,calibrated,calibration_id`
/// (RFC 4180 quoting; empty fields for unknown values; numbers round-trip).
void write_csv(std::ostream& out, std::span<const TargetRow> targets);
/// RFC 7946 GeoJSON FeatureCollection: Point geometries `[lon, lat, h]` (WGS84, longitude in
/// [-180, 180]), the target attributes as properties, no `crs` member.
void write_geojson(std::ostream& out, std::span<const TargetRow> targets);
/// KML 2.2: one Placemark per target in one Folder per session. KML altitudes are above the geoid,
/// which tnav does not model, so points are `clampToGround` and the ellipsoidal height is in the
/// ExtendedData (`h`).
void write_kml(std::ostream& out, std::span<const TargetRow> targets);
/// Cursor-on-Target 2.0: an `<events>` document with one `<event>` per target (type `a-u-G`,
/// how `h-e`), `point` with `hae` = ellipsoidal height and `ce`/`le` = CE90/LE90 (9999999.0, CoT's
/// "unknown", when the uncertainty is not known).
void write_cot(std::ostream& out, std::span<const TargetRow> targets);

void write(std::ostream& out, ExportFormat format, std::span<const TargetRow> targets);

} // namespace tnav::storage
