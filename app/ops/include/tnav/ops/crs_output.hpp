#pragma once
/// @file
/// Positions in a coordinate reference system and heights above the geoid, as every command
/// prints them: the options `--crs CODE`, `--geoid GRID` and `--strict-crs`, and the JSON keys
/// `"crs": {"code", "x", "y", "z", ...}` and `"geoid": {"model", "separation", "height"}` beside
/// the geodetic ones (core crs.hpp, geoid.hpp).

#include <tnav/ops/output.hpp>

#include <tnav/core/crs.hpp>
#include <tnav/core/geoid.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/types.hpp>
#include <tnav/storage/project.hpp>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tnav::ops
{

/// The options as typed.
struct CrsOptions
{
  std::string crs;   ///< --crs CODE: empty for none
  std::string geoid; ///< --geoid GRID: empty for EGM96
  bool strict = false;
  /// Where `crs` comes from, for the output: "option" (--crs, the default), "project" (the
  /// project's CRS) or "session origin" (the UTM zone of the session's origin, with_session_crs).
  std::string source = "option";
};

/// Adds `--crs CODE`, `--geoid GRID` and `--strict-crs` to `cmd`.
void add_crs_options(CLI::App& cmd, CrsOptions& options);

/// Adds `--references-crs CODE` and `--strict-crs` (import, calibrate of a CSV).
void add_references_crs_options(CLI::App& cmd, std::string& crs, bool& strict);

/// The CRS `code` of an input option (`--references-crs`, `--observer-crs`, the shell's `reference
/// --crs`): a UsageError naming `option` when PROJ does not know it, or under `strict` when its
/// transformation is inexact (else the warning on stderr).
[[nodiscard]] Crs input_crs(const std::string& code, bool strict, std::string_view option);

/// The point `text`, "X,Y,Z" in `crs` (plain numbers in its axis order and units), in WGS84 (Crs::to_wgs84): a ParseError naming `field`, the CRS and its axis order when a
/// coordinate is not a number, or the point lies outside the CRS's area of use.
[[nodiscard]] Geodetic parse_crs_point(std::string_view text, const Crs& crs, std::string_view field);

/// The reference points of `file`: `name, lat, lon, h [, sigma]` in WGS84, or with `crs` given
/// `name, x, y, z [, sigma]` in that CRS (core read_references_csv). Prints the CRS's warning (an
/// inexact transformation) on stderr, or refuses it with `strict`.
[[nodiscard]] std::vector<ReferencePoint> read_references(const std::string& file, const std::string& crs, bool strict);

/// The record of the CRS `code` for a project file (storage ProjectCrs: PROJ's name, WKT1 and
/// WKT2, its identifier). A UsageError naming `option` when PROJ does not know it, or under
/// `strict` when its transformation is inexact (else the warning on stderr).
[[nodiscard]] storage::ProjectCrs project_crs_record(const std::string& code, bool strict, std::string_view option);

/// `options` with the project's CRS as --crs when --crs was not given: the one rule by which
/// targets, measure, export (CSV), the shell and locate/inverse --project take it.
[[nodiscard]] CrsOptions with_project_crs(CrsOptions options, const storage::Project& project);

/// `options` with the CRS a session's positions are shown in: --crs when given, else the
/// project's CRS, else the UTM zone (UPS near the poles) of the session's origin with EGM96
/// heights (core `session_grid`: "EPSG:32652+5773"), the same for every point of the session. The
/// one rule of targets, the shell's list and uncertainty, measure and the CSV export.
[[nodiscard]] CrsOptions with_session_crs(
  CrsOptions options, const storage::Project& project, const storage::SessionInfo& session);

/// What the options make: the CRS (when given) and the geoid. Made once per command: it prints
/// the CRS's warning (an inexact transformation) on stderr once, or throws under --strict-crs.
class CrsOutput
{
public:
  explicit CrsOutput(const CrsOptions& options);

  /// Whether --crs or --geoid was given: without either, the output is as it was without them.
  [[nodiscard]] bool active() const { return crs_.has_value() || own_geoid_ != nullptr; }
  [[nodiscard]] const Crs* crs() const { return crs_ ? &*crs_ : nullptr; }
  [[nodiscard]] const Geoid& geoid() const { return *geoid_; }
  /// Where the CRS comes from (CrsOptions::source).
  [[nodiscard]] const std::string& source() const { return source_; }
  /// The line that says which CRS the positions are in and why, e.g. "coordinates in WGS 84 / UTM
  /// zone 52N + EGM96 height (EPSG:32652+5773), the UTM zone of the session's origin, for the
  /// whole session"; empty without a CRS.
  [[nodiscard]] std::string crs_line() const;

  /// `{"code", "name", "x", "y", "z", "axes", "exact", "accuracy"}` of `g` (x, y, z in the CRS's
  /// axis order and units).
  [[nodiscard]] nlohmann::ordered_json crs_json(const Geodetic& g) const;
  /// `{"model", "separation", "height"}`: N at `g` and the height above the geoid H = h - N.
  [[nodiscard]] nlohmann::ordered_json geoid_json(const Geodetic& g) const;
  /// Adds "crs" (with --crs) and "geoid" (with --crs or --geoid) to `j`.
  void add_json(nlohmann::ordered_json& j, const Geodetic& g) const;
  /// The same for two points (inverse, measure): "crs" holds the `to` point's x, y, z, and "from"
  /// and "to"; "geoid" the `to` point's separation and height, "from", "to" and the difference of
  /// the heights above the geoid.
  void add_json(nlohmann::ordered_json& j, const Geodetic& from, const Geodetic& to) const;
  /// The text rows: the CRS, its coordinates under their axis names, the height above the geoid.
  void add_rows(Table& table, const Geodetic& g, const std::string& prefix = "") const;

  /// `x y z` with their units, as the text rows print them.
  [[nodiscard]] std::string coordinates_text(const Vector3& xyz) const;

private:
  std::optional<Crs> crs_;
  std::string source_;
  std::unique_ptr<Geoid> own_geoid_;
  const Geoid* geoid_ = nullptr;
};

} // namespace tnav::ops
