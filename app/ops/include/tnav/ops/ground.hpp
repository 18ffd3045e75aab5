#pragma once
/// @file
/// The ground under a scene: a height model (`--terrain DEM`) and an image (`--imagery RASTER`),
/// any raster GDAL reads (GeoTIFF, JPEG2000, MBTiles, GeoPackage rasters, VRT, ...) in any CRS it
/// knows, resampled to a grid around the survey and put in the scene's ENU frame.

#include <tnav/storage/project.hpp>
#include <tnav/viz/scene.hpp>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

namespace tnav::ops
{

/// How a height model's heights are meant.
enum class TerrainHeights
{
  geoid,     ///< above the geoid (mean sea level, EGM96): most height models; h = H + N
  ellipsoid, ///< above the WGS84 ellipsoid
};

struct GroundRequest
{
  std::string terrain; ///< a height model (one band); empty: none
  std::string imagery; ///< an image (RGB, RGBA, grey or paletted); empty: none
  TerrainHeights heights = TerrainHeights::geoid;
  /// The most grid points along a side (the height model is resampled to at most this many).
  int max_grid = 512;
  /// The most image pixels along a side (the image is resampled, from its overviews when it has
  /// them, to at most this many: a texture the graphics can hold).
  int max_texture = 4096;
};

/// The area the ground covers: the survey's extent in the scene's ENU frame (stations, reference
/// points, targets, tracks) with a margin of a fifth of it on every side, at least 100 m.
struct GroundExtent
{
  double west = 0;
  double south = 0;
  double east = 0;
  double north = 0;
};
[[nodiscard]] GroundExtent ground_extent(const viz::SceneData& scene);

/// Sets `scene.ground` from the rasters of `request` (nothing when it names none). Throws
/// tnav::Error naming the file when GDAL cannot open it, it has no georeferencing, it does not
/// cover the survey, or a height model has more than one band.
void add_ground(viz::SceneData& scene, const GroundRequest& request);

/// The ground options as typed: `--terrain DEM`, `--imagery RASTER`, `--terrain-heights
/// geoid|ellipsoid`, `--no-terrain`, `--no-imagery`, the one definition `snapshot`, `view` and
/// `survey` share.
struct GroundOptions
{
  std::string terrain;
  std::string imagery;
  std::string heights; ///< empty: as the project remembers it, else geoid
  bool no_terrain = false; ///< leave out the project's remembered height model
  bool no_imagery = false; ///< leave out the project's remembered image
};
void add_ground_options(CLI::App& cmd, GroundOptions& options);
/// The request of the options alone; a UsageError naming --terrain-heights for another word, or
/// --no-terrain with --terrain (--no-imagery with --imagery).
[[nodiscard]] GroundRequest ground_request(const GroundOptions& options);

/// The request for a scene of `project`: the options' rasters and, where they name none and
/// --no-terrain / --no-imagery do not leave it out, the one the project remembers (storage
/// ProjectGround, a path relative to the project file's folder). A remembered raster that is not
/// there is left out, with a warning on stderr naming its path.
[[nodiscard]] GroundRequest project_ground_request(const storage::Project& project, const GroundOptions& options);

/// Makes `project` remember the rasters the options name (each path relative to the project
/// file's folder, or absolute on another root), and --terrain-heights with a height model; nothing
/// when they name none.
void remember_ground(storage::Project& project, const GroundOptions& options);

/// The rasters `from` remembers, their paths as a project file at `to` keeps them (relative to its
/// folder): what a merge into `to` carries when `to` remembers none.
[[nodiscard]] storage::ProjectGround moved_ground(const storage::Project& from, const std::filesystem::path& to);

/// What `snapshot`, `view` and `survey` do with the ground of a scene of `source`: for a project
/// file (FILE.gpkg), the project's request (project_ground_request) drawn under `scene`, and then
/// the rasters the options named remembered by it (a warning when the file cannot be written); for
/// an observation CSV the options' rasters alone. Throws as add_ground does.
void add_scene_ground(viz::SceneData& scene, const GroundOptions& options, const std::string& source);

/// Writes a synthetic ground around `scene` (what `tnav demo` draws under its survey), through
/// `write_file`: `dem`, a height model (GeoTIFF, WGS84 latitude and longitude, Float32 heights above
/// the EGM96 geoid) on which the first station stands 1.5 m above the ground and every target and
/// reference point shot from it lies 1 m above it, each line of sight from it 1 to 1.5 m above the
/// ground along its length, with a few hills that keep clear of them; and `image`, an
/// orthophoto-like RGB GeoTIFF of fields, woods on the hills and a road,
/// shaded by the relief. Both cover ground_extent(scene).
void write_synthetic_ground(
  const viz::SceneData& scene, const std::filesystem::path& dem, const std::filesystem::path& image);

} // namespace tnav::ops
