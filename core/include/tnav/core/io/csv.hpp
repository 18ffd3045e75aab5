#pragma once
/// @file
/// Readers of tnav's CSV input formats (docs/user-guide.md): observation files and reference point files.
/// A header row is required and columns may come in any order; columns tnav does not know are
/// ignored. Every error is a ParseError naming the source, line, column, value and what was
/// expected; a file with any bad row yields nothing (the caller imports all or nothing).

#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>

#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tnav
{

class Crs;

/// Parses an observation CSV: columns `time, kind, name, lat, lon, h, heading, pitch, range` and
/// optionally `roll`. `time` is ISO 8601 UTC (`2026-12-14T10:00:00.250Z`, an offset such as
/// `+02:00` is honoured) or seconds since an epoch. `source` names the input in messages.
[[nodiscard]] std::vector<Sighting> read_observations_csv(std::istream& in, std::string_view source);
/// The same, from a file; a file that cannot be opened is a tnav::Error naming it.
[[nodiscard]] std::vector<Sighting> read_observations_csv(const std::filesystem::path& file);
/// The same with the observer's position in `observer_crs`: columns `x, y, z` in the CRS's axis
/// order and units in place of `lat, lon, h` (for EPSG:32652+5773 easting, northing, height above
/// EGM96), each transformed to WGS84 (crs.hpp). The heading stays from true north. A position PROJ
/// cannot transform, or outside the CRS's area of use (its axes swapped), is a ParseError naming
/// the line and the axis order.
[[nodiscard]] std::vector<Sighting> read_observations_csv(std::istream& in, std::string_view source, const Crs& observer_crs);
[[nodiscard]] std::vector<Sighting> read_observations_csv(const std::filesystem::path& file, const Crs& observer_crs);

/// Parses a reference point CSV: `name, lat, lon, h` and optionally `sigma` (metres, > 0).
/// Names must be unique.
[[nodiscard]] std::vector<ReferencePoint> read_references_csv(std::istream& in, std::string_view source);
[[nodiscard]] std::vector<ReferencePoint> read_references_csv(const std::filesystem::path& file);
/// Parses a reference point CSV in `crs`: `name, x, y, z` and optionally `sigma`, x, y, z in the
/// CRS's axis order and units (for EPSG:32652+5773 easting, northing, height above EGM96), each
/// point transformed to WGS84 (crs.hpp). A point PROJ cannot transform, or that lands outside the
/// CRS's area of use (e.g. its axes swapped), is a ParseError naming the line and the axis order.
[[nodiscard]] std::vector<ReferencePoint> read_references_csv(std::istream& in, std::string_view source, const Crs& crs);
[[nodiscard]] std::vector<ReferencePoint> read_references_csv(const std::filesystem::path& file, const Crs& crs);

/// Writes an observation CSV that read_observations_csv reads back: a header row
/// `time,kind,name,lat,lon,h,heading,pitch,roll,range`, ISO 8601 times (milliseconds), positions
/// to 1e-9 deg and 1e-4 m, angles to 1e-6 deg, ranges to 1e-4 m; names quoted when they need it.
void write_observations_csv(std::ostream& out, std::span<const Sighting> sightings);

/// Splits one CSV record (RFC 4180: fields may be quoted, `""` is a quote inside quotes).
/// Throws ParseError naming `where` on an unterminated quote.
[[nodiscard]] std::vector<std::string> split_csv_record(std::string_view line, std::string_view where);

} // namespace tnav
