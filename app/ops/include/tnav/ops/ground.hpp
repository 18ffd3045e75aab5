#pragma once
/// @file
/// The ground under a scene: a height model (`--terrain DEM`) and an image (`--imagery RASTER`),
/// any raster GDAL reads (GeoTIFF, JPEG2000, MBTiles, GeoPackage rasters, VRT, ...) in any CRS it
/// knows, resampled to a grid around the survey and put in the scene's ENU frame.

#include <tnav/viz/scene.hpp>

#include <CLI/CLI.hpp>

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
/// geoid|ellipsoid`, the one definition `snapshot`, `view` and `report` share.
struct GroundOptions
{
  std::string terrain;
  std::string imagery;
  std::string heights = "geoid";
};
void add_ground_options(CLI::App& cmd, GroundOptions& options);
/// The request of the options; a UsageError naming --terrain-heights for another word.
[[nodiscard]] GroundRequest ground_request(const GroundOptions& options);

} // namespace tnav::ops
